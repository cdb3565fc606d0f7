//! Scenario file costs: loading and checking the 14-target sedan (parse, per-section decode,
//! every semantic check), serialising it back, and generating random target sets of 10 and 50
//! targets (paper section V.C.1) around it.

use criterion::{Criterion, criterion_group, criterion_main};
use scenario::{Scenario, random, sedan_dts14_path};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let path = sedan_dts14_path();
    let text = std::fs::read_to_string(&path).expect("sedan file");
    let dir = path.parent().expect("directory").to_path_buf();
    let sedan = Scenario::load(&path).expect("sedan is valid");
    let model = robot::Model::from_urdf_file(&sedan.robot.urdf_path).expect("URDF loads");
    let mut group = c.benchmark_group("scenario");
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(2));
    group.bench_function("check_sedan_dts14", |b| {
        b.iter(|| Scenario::parse_str(black_box(&text), "sedan.toml", &dir).expect("valid"))
    });
    group.bench_function("to_toml_sedan_dts14", |b| {
        b.iter(|| black_box(&sedan).to_toml_string())
    });
    for n in [10, 50] {
        group.bench_function(format!("random_{n}_targets"), |b| {
            b.iter(|| {
                random::generate_with(
                    &sedan,
                    &model,
                    &random::RandomSettings::new(n, 1000 + n as u64),
                )
                .expect("random targets")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
