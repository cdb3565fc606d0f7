//! Minimal readers for vehicle body meshes: Wavefront OBJ (`v` and `f` records, polygons fanned
//! into triangles, negative indices allowed) and STL (ASCII or binary). Reading stops with an
//! error past [`MAX_MESH_TRIANGLES`] triangles or [`MAX_MESH_VERTICES`] vertices, before the
//! memory for them is taken (a binary STL's announced count is checked first).

/// Most triangles a body mesh may have (a car body scan decimated for collision checks has
/// 10^4 to 10^5).
pub const MAX_MESH_TRIANGLES: usize = 1_000_000;
/// Most vertices a body mesh may have (an STL stores three per triangle).
pub const MAX_MESH_VERTICES: usize = 3 * MAX_MESH_TRIANGLES;

fn too_many(what: &str, limit: usize) -> String {
    format!(
        "mesh has more than {} {what}; the limit is {}: decimate the mesh",
        robot::number::compact(limit as f64),
        robot::number::compact(limit as f64)
    )
}

/// A triangle mesh as read from a file, in the file's own units and frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads an OBJ or STL mesh from `bytes`; `extension` (lower case, no dot) picks the format.
pub fn parse_mesh(bytes: &[u8], extension: &str) -> Result<RawMesh, String> {
    let mesh = match extension {
        "obj" => parse_obj(&String::from_utf8_lossy(bytes))?,
        "stl" => parse_stl(bytes)?,
        other => {
            return Err(format!(
                "unsupported mesh format `.{other}` (use .obj or .stl)"
            ));
        }
    };
    if mesh.triangles.is_empty() {
        return Err("mesh has no triangles".to_string());
    }
    if let Some(v) = mesh
        .vertices
        .iter()
        .find(|v| v.iter().any(|c| !c.is_finite()))
    {
        return Err(format!("mesh has a non-finite vertex {v:?}"));
    }
    Ok(mesh)
}

fn parse_obj(text: &str) -> Result<RawMesh, String> {
    let mut m = RawMesh::default();
    for (n, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse().unwrap_or(f64::NAN)).collect();
                if c.len() != 3 || c.iter().any(|x| x.is_nan()) {
                    return Err(format!("OBJ line {}: bad vertex `{}`", n + 1, clip(line)));
                }
                if m.vertices.len() == MAX_MESH_VERTICES {
                    return Err(too_many("vertices", MAX_MESH_VERTICES));
                }
                m.vertices.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let mut idx = Vec::new();
                for s in it {
                    let first = s.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| format!("OBJ line {}: bad face index `{}`", n + 1, clip(s)))?;
                    let nv = m.vertices.len() as i64;
                    let resolved = if i < 0 { nv + i } else { i - 1 };
                    if !(0..nv).contains(&resolved) {
                        return Err(format!("OBJ line {}: face index {i} out of range", n + 1));
                    }
                    if m.triangles.len() + idx.len() >= MAX_MESH_TRIANGLES + 2 {
                        return Err(too_many("triangles", MAX_MESH_TRIANGLES));
                    }
                    idx.push(resolved as u32);
                }
                if idx.len() < 3 {
                    return Err(format!(
                        "OBJ line {}: face with fewer than 3 vertices",
                        n + 1
                    ));
                }
                if m.triangles.len() + idx.len() - 2 > MAX_MESH_TRIANGLES {
                    return Err(too_many("triangles", MAX_MESH_TRIANGLES));
                }
                for k in 1..idx.len() - 1 {
                    m.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(m)
}

fn parse_stl(bytes: &[u8]) -> Result<RawMesh, String> {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(512)]).to_string();
    let looks_ascii = head.trim_start().starts_with("solid") && head.contains("facet");
    if looks_ascii {
        return parse_stl_ascii(&String::from_utf8_lossy(bytes));
    }
    if bytes.len() < 84 {
        return Err("binary STL shorter than its 84-byte header".to_string());
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    if count > MAX_MESH_TRIANGLES {
        return Err(format!(
            "binary STL announces {} triangles; the limit is {}: decimate the mesh",
            robot::number::compact(count as f64),
            robot::number::compact(MAX_MESH_TRIANGLES as f64)
        ));
    }
    if bytes.len() < 84 + count.saturating_mul(50) {
        return Err(format!(
            "binary STL announces {count} triangles but holds {} bytes",
            bytes.len()
        ));
    }
    let mut m = RawMesh {
        vertices: Vec::with_capacity(3 * count),
        triangles: Vec::with_capacity(count),
    };
    for t in 0..count {
        let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let f = |k: usize| {
            let o = 12 + 4 * k;
            f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64
        };
        let base = m.vertices.len() as u32;
        for v in 0..3 {
            m.vertices.push([f(3 * v), f(3 * v + 1), f(3 * v + 2)]);
        }
        m.triangles.push([base, base + 1, base + 2]);
    }
    Ok(m)
}

fn parse_stl_ascii(text: &str) -> Result<RawMesh, String> {
    let mut m = RawMesh::default();
    for (n, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            let c: Vec<f64> = it.take(3).map(|s| s.parse().unwrap_or(f64::NAN)).collect();
            if c.len() != 3 || c.iter().any(|x| x.is_nan()) {
                return Err(format!("STL line {}: bad vertex `{}`", n + 1, clip(line)));
            }
            if m.vertices.len() == MAX_MESH_VERTICES {
                return Err(too_many("vertices", MAX_MESH_VERTICES));
            }
            m.vertices.push([c[0], c[1], c[2]]);
        }
    }
    if m.vertices.len() % 3 != 0 {
        return Err("ASCII STL vertex count is not a multiple of 3".to_string());
    }
    m.triangles = (0..m.vertices.len() as u32 / 3)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Ok(m)
}

/// At most 40 characters of `s` (a bad line of a binary file can be megabytes long).
fn clip(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_quad_is_fanned_and_negative_indices_resolve() {
        let m = parse_mesh(
            b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/2 3/3 4/4\nf -4 -3 -2\n",
            "obj",
        )
        .unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert!(parse_mesh(b"v 0 0 0\nf 1 2 3\n", "obj").is_err());
    }

    #[test]
    fn stl_ascii_and_binary_agree() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let a = parse_mesh(ascii.as_bytes(), "stl").unwrap();
        let mut bin = vec![0u8; 80];
        bin.extend(1u32.to_le_bytes());
        bin.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            bin.extend(v.iter().flat_map(|x| x.to_le_bytes()));
        }
        bin.extend([0u8; 2]);
        let b = parse_mesh(&bin, "stl").unwrap();
        assert_eq!(a, b);
        assert!(parse_mesh(&bin[..100], "stl").is_err());
        // A header announcing four billion triangles is refused before anything is allocated.
        bin[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = parse_mesh(&bin, "stl").unwrap_err();
        assert!(
            e.contains("announces 4.29497e9 triangles; the limit is 1e6"),
            "{e}"
        );
    }

    #[test]
    fn a_face_fanned_past_the_triangle_limit_is_refused() {
        let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
        for _ in 0..MAX_MESH_TRIANGLES + 3 {
            obj.push_str(" 1");
        }
        let e = parse_mesh(obj.as_bytes(), "obj").unwrap_err();
        assert!(e.contains("more than 1e6 triangles"), "{e}");
    }
}
