//! Separation of the generalized sub-tour elimination constraints (GSEC) of the cut-loop MIP
//! ([`super::mip_cut_loop`]) at a fractional or integer point: for a set `S` of candidates and
//! `k` in `S`, a route from the start to the end that stops at `k` crosses into `S` and out of
//! it, so `x(delta(S)) >= 2 z_k` (undirected) or `x(delta_in(S)) >= z_k` (directed). A point
//! violates one exactly when the maximum flow from the start to `k` over the links' values is
//! below `2 z_k` (`z_k`); the minimum cut then gives `S` (Padberg and Rinaldi's separation of
//! sub-tour constraints, here for a path with optional stops).

/// A GSEC: the candidate nodes of `S` (sorted) and the node `k` in `S`; `k = 0` (the start, in
/// no `S`) stands for the plain sub-tour constraint `x(E(S)) <= |S| - 1`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct SubtourCut {
    /// Nodes of `S` (candidates only, `1..=m`), sorted.
    pub set: Vec<usize>,
    /// The node whose stop the cut bounds.
    pub k: usize,
}

/// A link with its value at the point being separated.
#[derive(Clone, Copy, Debug)]
pub struct LinkValue {
    /// Tail (or one end) node.
    pub from: usize,
    /// Head (or the other end) node.
    pub to: usize,
    /// Value in `[0, 1]`.
    pub value: f64,
}

/// Violations smaller than this are not cuts.
const VIOLATION: f64 = 1e-6;
/// Link values at or below this are out of the support graph.
const SUPPORT: f64 = 1e-9;

/// Residual graph for the maximum flow (Dinic's algorithm on adjacency lists).
#[derive(Clone)]
struct FlowGraph {
    head: Vec<usize>,
    cap: Vec<f64>,
    adj: Vec<Vec<usize>>,
}

impl FlowGraph {
    fn new(nodes: usize) -> Self {
        Self {
            head: Vec::new(),
            cap: Vec::new(),
            adj: vec![Vec::new(); nodes],
        }
    }

    /// An arc `a -> b` of capacity `c_ab` with its reverse of capacity `c_ba`.
    fn add(&mut self, a: usize, b: usize, c_ab: f64, c_ba: f64) {
        self.adj[a].push(self.head.len());
        self.head.push(b);
        self.cap.push(c_ab);
        self.adj[b].push(self.head.len());
        self.head.push(a);
        self.cap.push(c_ba);
    }

    /// Maximum flow from `s` to `t` (the capacities are restored afterwards) and the nodes on
    /// the sink side of the minimum cut with the smallest sink side (those that still reach `t`
    /// in the residual graph): the smaller the set, the fewer terms its cut has.
    fn min_cut(&mut self, s: usize, t: usize) -> (f64, Vec<bool>) {
        let saved = self.cap.clone();
        let n = self.adj.len();
        let mut flow = 0.0;
        let mut level = vec![usize::MAX; n];
        loop {
            level.iter_mut().for_each(|l| *l = usize::MAX);
            level[s] = 0;
            let mut queue = std::collections::VecDeque::from([s]);
            while let Some(a) = queue.pop_front() {
                for &e in &self.adj[a] {
                    let b = self.head[e];
                    if self.cap[e] > SUPPORT && level[b] == usize::MAX {
                        level[b] = level[a] + 1;
                        queue.push_back(b);
                    }
                }
            }
            if level[t] == usize::MAX {
                break;
            }
            let mut next = vec![0usize; n];
            loop {
                let pushed = self.augment(s, t, f64::INFINITY, &level, &mut next);
                if pushed <= SUPPORT {
                    break;
                }
                flow += pushed;
            }
        }
        let mut sink_side = vec![false; n];
        sink_side[t] = true;
        let mut queue = std::collections::VecDeque::from([t]);
        while let Some(b) = queue.pop_front() {
            for &e in &self.adj[b] {
                let c = self.head[e];
                if self.cap[e ^ 1] > SUPPORT && !sink_side[c] {
                    sink_side[c] = true;
                    queue.push_back(c);
                }
            }
        }
        self.cap = saved;
        (flow, sink_side)
    }

    fn augment(
        &mut self,
        a: usize,
        t: usize,
        limit: f64,
        level: &[usize],
        next: &mut [usize],
    ) -> f64 {
        if a == t {
            return limit;
        }
        while next[a] < self.adj[a].len() {
            let e = self.adj[a][next[a]];
            let b = self.head[e];
            if self.cap[e] > SUPPORT && level[b] == level[a] + 1 {
                let pushed = self.augment(b, t, limit.min(self.cap[e]), level, next);
                if pushed > SUPPORT {
                    self.cap[e] -= pushed;
                    self.cap[e ^ 1] += pushed;
                    return pushed;
                }
            }
            next[a] += 1;
        }
        0.0
    }
}

/// The violated GSECs at a point: `nodes` is `m + 2` (start 0, candidates `1..=m`, end
/// `m + 1`), `z[k - 1]` the stop value of node `k`, `links` the positive link values. With
/// `directed`, links are arcs and the bound is `x(delta_in(S)) >= z_k`; else edges with
/// `x(delta(S)) >= 2 z_k` (the start and the end count as one node, outside every `S`).
/// One cut per candidate at most (the minimum cut from the start to it), deduplicated.
pub fn separate(nodes: usize, z: &[f64], links: &[LinkValue], directed: bool) -> Vec<SubtourCut> {
    let end = nodes - 1;
    let mut g = support_graph(nodes, 0, links, directed);
    let need = if directed { 1.0 } else { 2.0 };
    let mut cuts = std::collections::BTreeSet::new();
    for k in 1..end {
        let zk = z[k - 1];
        if zk <= VIOLATION {
            continue;
        }
        let (flow, sink_side) = g.min_cut(0, k);
        if flow < need * zk - VIOLATION {
            let set: Vec<usize> = (1..end).filter(|&v| sink_side[v]).collect();
            cuts.insert(SubtourCut { set, k });
        }
    }
    cuts.into_iter().collect()
}

/// The support graph of the links' values over `nodes` nodes and `extra` more (with no links);
/// undirected, the end is merged into the start.
fn support_graph(nodes: usize, extra: usize, links: &[LinkValue], directed: bool) -> FlowGraph {
    let end = nodes - 1;
    let node = |v: usize| if !directed && v == end { 0 } else { v };
    let mut g = FlowGraph::new(nodes + extra);
    for l in links.iter().filter(|l| l.value > SUPPORT) {
        let (a, b) = (node(l.from), node(l.to));
        if a == b {
            continue;
        }
        if directed {
            g.add(a, b, l.value, 0.0);
        } else {
            g.add(a, b, l.value, l.value);
        }
    }
    g
}

/// The violated cover cuts at a point ([`super::cuts::Cut::Cover`]): for each target served
/// by two candidates or more (`covers`: each target's candidate nodes), the set `S` holding
/// them whose links in carry less than 1 (whose boundary less than 2, undirected), from the
/// minimum cut between the start and all of them at once (the smallest such `S`),
/// deduplicated. A target with one candidate needs none: its stop is forced and its GSECs say
/// the same.
pub fn separate_covers(
    nodes: usize,
    covers: &[Vec<usize>],
    links: &[LinkValue],
    directed: bool,
) -> Vec<Vec<usize>> {
    let end = nodes - 1;
    // One more node, the sink, that every candidate of the target feeds without limit.
    let g = support_graph(nodes, 1, links, directed);
    let sink = nodes;
    let need = if directed { 1.0 } else { 2.0 };
    let mut out = std::collections::BTreeSet::new();
    for c in covers.iter().filter(|c| c.len() >= 2) {
        let mut h = g.clone();
        for &k in c {
            h.add(k, sink, f64::INFINITY, 0.0);
        }
        let (flow, sink_side) = h.min_cut(0, sink);
        if flow < need - VIOLATION {
            out.insert((1..end).filter(|&v| sink_side[v]).collect::<Vec<usize>>());
        }
    }
    out.into_iter().collect()
}

/// The sub-tours of an integer point: the connected components of its support graph that
/// hold neither the start nor the end, each as a cut at its first node.
pub fn subtours(nodes: usize, links: &[LinkValue]) -> Vec<SubtourCut> {
    let end = nodes - 1;
    let mut parent: Vec<usize> = (0..nodes).collect();
    fn find(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let mut touched = vec![false; nodes];
    for l in links.iter().filter(|l| l.value > 0.5) {
        touched[l.from] = true;
        touched[l.to] = true;
        let (a, b) = (find(&mut parent, l.from), find(&mut parent, l.to));
        parent[a] = b;
    }
    let root_start = find(&mut parent, 0);
    let root_end = find(&mut parent, end);
    let mut sets: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for v in (1..end).filter(|&v| touched[v]) {
        let r = find(&mut parent, v);
        if r != root_start && r != root_end {
            sets.entry(r).or_default().push(v);
        }
    }
    sets.into_values()
        .map(|set| SubtourCut { k: set[0], set })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: usize, to: usize, value: f64) -> LinkValue {
        LinkValue { from, to, value }
    }

    #[test]
    fn a_disjoint_cycle_is_cut_and_a_path_is_not() {
        // Start 0 -> 1 -> 2 -> end 5, and a cycle 3 - 4 beside it (nodes 0..=5, m = 4).
        let z = [1.0, 1.0, 1.0, 1.0];
        let path = [link(0, 1, 1.0), link(1, 2, 1.0), link(2, 5, 1.0)];
        let cycle_u = [link(3, 4, 1.0), link(3, 4, 1.0)];
        let mut links: Vec<LinkValue> = path.to_vec();
        links.extend(cycle_u);
        let cuts = separate(6, &z, &links, false);
        assert_eq!(
            cuts,
            vec![
                SubtourCut {
                    set: vec![3, 4],
                    k: 3
                },
                SubtourCut {
                    set: vec![3, 4],
                    k: 4
                },
            ]
        );
        assert_eq!(
            subtours(6, &links),
            vec![SubtourCut {
                set: vec![3, 4],
                k: 3
            }]
        );
        // Directed: the cycle 3 -> 4 -> 3.
        let mut arcs: Vec<LinkValue> = path.to_vec();
        arcs.extend([link(3, 4, 1.0), link(4, 3, 1.0)]);
        assert_eq!(separate(6, &z, &arcs, true).len(), 2);
        // The whole path with every stop on it: nothing to cut.
        let full = [
            link(0, 1, 1.0),
            link(1, 2, 1.0),
            link(2, 3, 1.0),
            link(3, 4, 1.0),
            link(4, 5, 1.0),
        ];
        assert!(separate(6, &z, &full, false).is_empty());
        assert!(separate(6, &z, &full, true).is_empty());
        assert!(subtours(6, &full).is_empty());
    }

    #[test]
    fn a_target_whose_candidates_share_a_weak_entry_gets_a_cover_cut() {
        // Start 0 -> 1 -> end 4; target served by candidates 2 and 3 (z = 1/2 each), reached
        // only from 1 by links of 1/4: each GSEC x(in(S)) >= z_k = 1/2 holds at 1/2, but the
        // route must enter {2, 3}, and only 1/2 does.
        let z = [1.0, 0.5, 0.5];
        let links = [
            link(0, 1, 1.0),
            link(1, 4, 1.0),
            link(1, 2, 0.25),
            link(1, 3, 0.25),
            link(2, 3, 0.25),
            link(3, 2, 0.25),
            link(2, 1, 0.25),
            link(3, 1, 0.25),
        ];
        assert!(separate(5, &z, &links, true).is_empty());
        let covers = [vec![1], vec![2, 3]];
        assert_eq!(separate_covers(5, &covers, &links, true), vec![vec![2, 3]]);
        // A target with one candidate has no cover cut; one entered by a full link neither.
        let entered = [
            link(0, 2, 1.0),
            link(2, 4, 1.0),
            link(1, 3, 0.5),
            link(3, 1, 0.5),
        ];
        assert!(separate_covers(5, &covers, &entered, true).is_empty());
        // Undirected, the boundary must carry 2: the edges 1-2 and 1-3 at 1/2 carry 1.
        let edges = [
            link(0, 1, 1.0),
            link(1, 4, 1.0),
            link(1, 2, 0.5),
            link(1, 3, 0.5),
            link(2, 3, 0.5),
        ];
        assert_eq!(separate_covers(5, &covers, &edges, false), vec![vec![2, 3]]);
    }

    #[test]
    fn a_fractional_point_connected_too_weakly_is_cut() {
        // Node 3 (z = 1) hangs on the path by links of 0.5 only: its cut carries 1 < 2.
        let z = [1.0, 1.0, 1.0];
        let links = [
            link(0, 1, 1.0),
            link(1, 2, 1.0),
            link(2, 4, 1.0),
            link(1, 3, 0.25),
            link(2, 3, 0.25),
            link(3, 3, 0.0),
        ];
        let cuts = separate(5, &z, &links, false);
        assert_eq!(cuts, vec![SubtourCut { set: vec![3], k: 3 }]);
    }
}
