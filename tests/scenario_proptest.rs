//! Property test: mutated and truncated versions of the valid scenarios, and random bytes, never
//! panic; each yields a scenario or errors that all carry a line and column inside the input.

use proptest::prelude::*;
use scenario::{Scenario, ScenarioErrors, sedan_dts14_path};
use std::path::{Path, PathBuf};

fn sedan_text() -> String {
    std::fs::read_to_string(sedan_dts14_path()).unwrap()
}

fn dir() -> PathBuf {
    sedan_dts14_path().parent().unwrap().to_path_buf()
}

fn assert_located(text: &str, result: Result<Scenario, ScenarioErrors>) {
    if let Err(errors) = result {
        assert!(
            !errors.diagnostics.is_empty(),
            "an error without diagnostics"
        );
        let n_lines = text.lines().count().max(1) + 1;
        for d in &errors.diagnostics {
            assert!(
                d.line >= 1 && d.line <= n_lines,
                "line {} of {n_lines}: {d}",
                d.line
            );
            assert!(d.column >= 1, "{d}");
        }
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn check(text: &str) {
    assert_located(text, Scenario::parse_str(text, "fuzz.toml", &dir()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn truncated_sedan_never_panics(cut in 0usize..20_000) {
        let t = sedan_text();
        let cut = floor_char_boundary(&t, cut % (t.len() + 1));
        check(&t[..cut]);
    }

    #[test]
    fn sedan_with_a_replaced_span_never_panics(
        start in 0usize..20_000,
        len in 0usize..40,
        insert in "[ -~\n\\[\\]=\"{},.0-9eE+-]{0,12}",
    ) {
        let t = sedan_text();
        let a = floor_char_boundary(&t, start % (t.len() + 1));
        let b = floor_char_boundary(&t, a + len);
        let mutated = format!("{}{}{}", &t[..a], insert, &t[b..]);
        check(&mutated);
    }

    #[test]
    fn sedan_with_a_deleted_or_doubled_line_never_panics(line in 0usize..400, double in any::<bool>()) {
        let t = sedan_text();
        let mut lines: Vec<&str> = t.lines().collect();
        let i = line % lines.len();
        if double { lines.insert(i, lines[i]); } else { lines.remove(i); }
        check(&(lines.join("\n") + "\n"));
    }

    #[test]
    fn numbers_replaced_by_extremes_never_panic(which in 0usize..2_000, value in prop_oneof![
        Just("nan".to_string()), Just("inf".to_string()), Just("-inf".to_string()),
        Just("1e308".to_string()), Just("-0.0".to_string()), Just("0".to_string()),
        Just("\"text\"".to_string()), Just("[]".to_string()), any::<f64>().prop_map(|f| format!("{f:?}")),
    ]) {
        let t = sedan_text();
        let starts: Vec<usize> = t.match_indices(|c: char| c.is_ascii_digit()).map(|(i, _)| i).collect();
        let a = starts[which % starts.len()];
        let b = a + t[a..].find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(0);
        let mutated = format!("{}{}{}", &t[..a], value, &t[b..]);
        check(&mutated);
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let text = String::from_utf8_lossy(&bytes).to_string();
        check(&text);
    }
}

#[test]
fn invalid_utf8_file_is_located() {
    let path =
        std::env::temp_dir().join(format!("inspect_scenario_utf8_{}.toml", std::process::id()));
    std::fs::write(&path, b"[vehicle]\nname = \"a\xff\"\n").unwrap();
    let errors = Scenario::load(&path).unwrap_err();
    let _ = std::fs::remove_file(&path);
    assert_eq!(errors.diagnostics[0].line, 2, "{errors}");
    assert!(errors.to_string().contains("not valid UTF-8"));
    let _ = Path::new("unused");
}
