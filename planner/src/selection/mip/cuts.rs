//! The cuts of the cut-loop MIP ([`super::cut_loop`]) beyond the minimum-cut GSECs and cover
//! cuts of [`super::subtour`]: their rows, their slack at a point, and the separation of 2-set
//! GSECs and blossoms.

use super::model::Links;
use super::subtour::{LinkValue, SubtourCut};
use coin_cbc::{Col, Model};
use std::collections::BTreeSet;

/// A cut of the pool.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Cut {
    /// A GSEC.
    Gsec(SubtourCut),
    /// A 2-matching (blossom) inequality `x(E(H)) + x(F) <= z(H) + (|F| - 1) / 2` for a handle
    /// `H` of candidates and an odd set `F` of links across its boundary: a route visits `H` in
    /// segments, each with one link fewer than stops and two crossings, so
    /// `x(E(H)) <= z(H) - ceil(x(delta(H)) / 2)` (Grotschel and Padberg's 2-matching
    /// inequalities, with the stops' variables on the right).
    Blossom {
        handle: Vec<usize>,
        teeth: Vec<usize>,
    },
    /// A cover cut `x(delta_in(S)) >= 1` (`x(delta(S)) >= 2` over edges) for a set `S` of
    /// candidates (sorted) that holds every candidate serving some target: a route stops at one
    /// of them, so it enters `S` (Gendreau, Laporte and Semet, "The covering tour problem",
    /// 1997). Stronger than the GSECs of `S` when the target's candidates share its cover.
    Cover(Vec<usize>),
}

/// The live links inside the candidate set `s` (each edge once when undirected) and those into
/// it (across its boundary, for edges).
fn set_columns(links: &Links, x: &[Option<Col>], s: &[usize]) -> (Vec<Col>, Vec<Col>) {
    let mut in_set = vec![false; links.nodes];
    s.iter().for_each(|&v| in_set[v] = true);
    let live = |a: usize, b: usize| links.link(a, b).and_then(|l| x[l]);
    let inside = s
        .iter()
        .flat_map(|&a| s.iter().map(move |&b| (a, b)))
        .filter(|&(a, b)| a != b && (links.directed || a < b))
        .filter_map(|(a, b)| live(a, b))
        .collect();
    let across = s
        .iter()
        .flat_map(|&b| (0..links.nodes).map(move |a| (a, b)))
        .filter(|&(a, _)| !in_set[a])
        .filter_map(|(a, b)| live(a, b))
        .collect();
    (inside, across)
}

/// A GSEC row in the form with fewer terms: the links inside `S` at most `z(S) - z_k`, or the
/// links across its boundary (into it, for arcs) at least `2 z_k` (`z_k`).
pub(super) fn add_cut(
    model: &mut Model,
    links: &Links,
    z: &[Option<Col>],
    x: &[Option<Col>],
    cut: &SubtourCut,
) {
    let s = &cut.set;
    let r = model.add_row();
    let (inside_cols, across_cols) = set_columns(links, x, s);
    let (inside, across) = (inside_cols.len(), across_cols.len());
    if cut.k == 0 {
        model.set_row_upper(r, (s.len() - 1) as f64);
        for &a in s {
            for &b in s {
                if a != b
                    && (links.directed || a < b)
                    && let Some(c) = links.link(a, b).and_then(|l| x[l])
                {
                    model.set_weight(r, c, 1.0);
                }
            }
        }
    } else if inside <= across {
        model.set_row_upper(r, 0.0);
        for c in inside_cols {
            model.set_weight(r, c, 1.0);
        }
        for &a in s {
            if let Some(c) = z[a - 1] {
                model.set_weight(r, c, if a == cut.k { 0.0 } else { -1.0 });
            }
        }
    } else {
        model.set_row_lower(r, 0.0);
        for c in across_cols {
            model.set_weight(r, c, 1.0);
        }
        if let Some(c) = z[cut.k - 1] {
            model.set_weight(r, c, if links.directed { -1.0 } else { -2.0 });
        }
    }
}

/// A cover cut's row in the form with fewer terms: the links inside `S` at most `z(S) - 1`, or
/// the links into (across) it at least 1 (2).
pub(super) fn add_cover(
    model: &mut Model,
    links: &Links,
    z: &[Option<Col>],
    x: &[Option<Col>],
    s: &[usize],
) {
    let r = model.add_row();
    let (inside_cols, across_cols) = set_columns(links, x, s);
    if inside_cols.len() <= across_cols.len() {
        model.set_row_upper(r, -1.0);
        for c in inside_cols {
            model.set_weight(r, c, 1.0);
        }
        for &a in s {
            if let Some(c) = z[a - 1] {
                model.set_weight(r, c, -1.0);
            }
        }
    } else {
        model.set_row_lower(r, if links.directed { 1.0 } else { 2.0 });
        for c in across_cols {
            model.set_weight(r, c, 1.0);
        }
    }
}

/// Each link's value at a point (0 for the links not in `vals`).
pub(super) fn link_values(links: &Links, vals: &[LinkValue]) -> Vec<f64> {
    let mut xv = vec![0.0; links.pairs.len()];
    for v in vals {
        if let Some(l) = links.link(v.from, v.to) {
            xv[l] += v.value;
        }
    }
    xv
}

/// The slack of a cut at a point that meets the degree rows (where a GSEC's two forms agree).
pub(super) fn cut_slack(cut: &Cut, links: &Links, z: &[f64], xv: &[f64]) -> f64 {
    let inside = |s: &[usize]| -> f64 {
        let mut t = 0.0;
        for &a in s {
            for &b in s {
                if a != b && (links.directed || a < b) {
                    t += links.link(a, b).map_or(0.0, |l| xv[l]);
                }
            }
        }
        t
    };
    match cut {
        Cut::Gsec(c) if c.k == 0 => (c.set.len() - 1) as f64 - inside(&c.set),
        Cut::Gsec(c) => c.set.iter().map(|&v| z[v - 1]).sum::<f64>() - z[c.k - 1] - inside(&c.set),
        Cut::Cover(set) => set.iter().map(|&v| z[v - 1]).sum::<f64>() - 1.0 - inside(set),
        Cut::Blossom { handle, teeth } => {
            handle.iter().map(|&v| z[v - 1]).sum::<f64>() + ((teeth.len() - 1) / 2) as f64
                - inside(handle)
                - teeth.iter().map(|&l| xv[l]).sum::<f64>()
        }
    }
}

/// A blossom row: the links inside the handle and the teeth at most `z(H) + (|F| - 1) / 2`.
pub(super) fn add_blossom(
    model: &mut Model,
    links: &Links,
    z: &[Option<Col>],
    x: &[Option<Col>],
    handle: &[usize],
    teeth: &[usize],
) {
    let r = model.add_row();
    model.set_row_upper(r, ((teeth.len() - 1) / 2) as f64);
    for &a in handle {
        for &b in handle {
            if a != b
                && (links.directed || a < b)
                && let Some(c) = links.link(a, b).and_then(|l| x[l])
            {
                model.set_weight(r, c, 1.0);
            }
        }
        if let Some(c) = z[a - 1] {
            model.set_weight(r, c, -1.0);
        }
    }
    for &l in teeth {
        if let Some(c) = x[l] {
            model.set_weight(r, c, 1.0);
        }
    }
}

/// Blossoms a point violates, by the odd-component heuristic: each handle is a connected
/// component of the links with fractional values between candidates, its teeth the links
/// across its boundary at 1 (made odd by adding the largest fractional one, or dropping the
/// smallest).
pub(super) fn separate_blossoms(links: &Links, z: &[f64], vals: &[LinkValue]) -> Vec<Cut> {
    let end = links.nodes - 1;
    let frac = |v: f64| v > 1e-6 && v < 1.0 - 1e-6;
    let mut parent: Vec<usize> = (0..links.nodes).collect();
    fn find(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let candidate = |v: usize| v >= 1 && v < end;
    let mut in_frac = vec![false; links.nodes];
    for l in vals
        .iter()
        .filter(|l| frac(l.value) && candidate(l.from) && candidate(l.to))
    {
        in_frac[l.from] = true;
        in_frac[l.to] = true;
        let (a, b) = (find(&mut parent, l.from), find(&mut parent, l.to));
        parent[a] = b;
    }
    let mut comps: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for v in (1..end).filter(|&v| in_frac[v]) {
        let r = find(&mut parent, v);
        comps.entry(r).or_default().push(v);
    }
    let mut out = Vec::new();
    for handle in comps.into_values().filter(|h| h.len() >= 3) {
        let mut in_h = vec![false; links.nodes];
        handle.iter().for_each(|&v| in_h[v] = true);
        let mut inside = 0.0;
        let mut crossing: Vec<(f64, usize)> = Vec::new();
        for v in vals {
            let (a, b) = (in_h[v.from], in_h[v.to]);
            let Some(l) = links.link(v.from, v.to) else {
                continue;
            };
            if a && b {
                inside += v.value;
            } else if a != b {
                crossing.push((v.value, l));
            }
        }
        crossing.sort_by(|p, q| q.0.total_cmp(&p.0).then(p.1.cmp(&q.1)));
        let mut teeth: Vec<(f64, usize)> = crossing
            .iter()
            .copied()
            .filter(|(v, _)| *v > 1.0 - 1e-6)
            .collect();
        if teeth.len().is_multiple_of(2) {
            match crossing.get(teeth.len()) {
                Some(&next) if next.0 > 1e-6 => teeth.push(next),
                _ => {
                    teeth.pop();
                }
            }
        }
        if teeth.is_empty() {
            continue;
        }
        let zh: f64 = handle.iter().map(|&v| z[v - 1]).sum();
        let lhs = inside + teeth.iter().map(|t| t.0).sum::<f64>();
        if lhs > zh + ((teeth.len() - 1) / 2) as f64 + 1e-6 {
            let mut teeth: Vec<usize> = teeth.into_iter().map(|t| t.1).collect();
            teeth.sort_unstable();
            out.push(Cut::Blossom { handle, teeth });
        }
    }
    out
}

/// The 2-set GSECs a point violates: a link between two candidates (both arcs of the pair, for
/// arcs) carrying more than the smaller stop's value.
pub(super) fn separate_pairs(links: &Links, z: &[f64], vals: &[LinkValue]) -> Vec<SubtourCut> {
    let end = links.nodes - 1;
    let mut on_pair = vec![0.0; links.pairs.len()];
    for v in vals {
        if let Some(l) = links.link(v.from.min(v.to), v.from.max(v.to)) {
            on_pair[l] += v.value;
        } else if let Some(l) = links.link(v.from, v.to) {
            on_pair[l] += v.value;
        }
    }
    let mut out = BTreeSet::new();
    for v in vals {
        let (a, b) = (v.from.min(v.to), v.from.max(v.to));
        if a == 0 || b == end {
            continue;
        }
        let Some(l) = links.link(a, b) else { continue };
        let (za, zb) = (z[a - 1], z[b - 1]);
        if on_pair[l] > za.min(zb) + 1e-6 {
            // x(S) <= z(S) - z_k with k the larger stop: the link at most the smaller.
            let k = if za >= zb { a } else { b };
            out.insert(SubtourCut { set: vec![a, b], k });
        }
    }
    out.into_iter().collect()
}
