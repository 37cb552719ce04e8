//! `zweibein info`: what a file holds, before and after the repairs.

use anyhow::Result;

use zweibein::mesh;

use super::args::Input;

pub(crate) fn info(input: &Input, json: bool) -> Result<()> {
    let loaded = input.load()?;
    let s = mesh::stats::stats(&loaded.soup);
    let (repairs, repaired) = loaded.repaired();
    if json {
        let mut v = serde_json::to_value(&s)?;
        v["file"] = serde_json::Value::String(loaded.name.clone());
        v["closed"] = serde_json::Value::Bool(s.closed());
        v["notes"] = serde_json::to_value(&loaded.soup.notes)?;
        v["repairs"] = serde_json::to_value(&repairs)?;
        v["repaired"] = serde_json::json!({
            "vertices": repaired.vertices - repaired.isolated_vertices,
            "faces": repaired.faces,
            "boundary_loops": repaired.boundary_loops,
            "components": repaired.components,
            "euler_characteristic": repaired.euler_characteristic,
            "non_manifold_edges": repaired.non_manifold_edges,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let arity_name = |a: usize| match a {
        3 => "triangles".to_string(),
        4 => "quads".to_string(),
        n => format!("{n}-gons"),
    };
    println!("file: {}", loaded.name);
    println!("vertices: {}", s.vertices);
    if s.isolated_vertices > 0 {
        println!(
            "  of which isolated (used by no face): {}",
            s.isolated_vertices
        );
    }
    let by_arity: Vec<String> = s
        .faces_by_arity
        .iter()
        .map(|&(a, n)| format!("{n} {}", arity_name(a)))
        .collect();
    println!("faces: {} ({})", s.faces, by_arity.join(", "));
    println!("edges: {}", s.edges);
    if s.closed() {
        println!("boundary: none (closed)");
    } else {
        println!(
            "boundary: {} edges in {} loops",
            s.boundary_edges, s.boundary_loops
        );
    }
    if s.non_manifold_edges > 0 {
        println!("non-manifold edges: {}", s.non_manifold_edges);
    }
    if s.inconsistent_edges > 0 {
        println!("edges with inconsistent winding: {}", s.inconsistent_edges);
    }
    println!("components: {}", s.components);
    println!("Euler characteristic: {}", s.euler_characteristic);
    let regular = if s.faces_by_arity == [(3, s.faces)] {
        Some(6)
    } else if s.faces_by_arity == [(4, s.faces)] {
        Some(4)
    } else {
        None
    };
    let fmt_hist = |h: &[(usize, usize)], skip: Option<usize>| -> String {
        let parts: Vec<String> = h
            .iter()
            .filter(|(v, _)| Some(*v) != skip)
            .map(|(v, n)| format!("{n} of valence {v}"))
            .collect();
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    };
    match regular {
        Some(r) => println!(
            "irregular interior vertices (valence ≠ {r}): {}",
            fmt_hist(&s.interior_valence, Some(r))
        ),
        None => println!(
            "interior vertex valences: {}",
            fmt_hist(&s.interior_valence, None)
        ),
    }
    if !s.closed() {
        let skip = regular.map(|r| r / 2);
        println!(
            "irregular boundary vertices (valence ≠ {}): {}",
            skip.map_or("-".into(), |s| s.to_string()),
            fmt_hist(&s.boundary_valence, skip)
        );
    }
    if let Some((lo, hi)) = s.bounding_box {
        println!(
            "bounding box: [{:.6}, {:.6}, {:.6}] – [{:.6}, {:.6}, {:.6}]",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        );
    }
    for note in &loaded.soup.notes {
        println!("note: {note}");
    }
    for note in repairs.notes() {
        println!("note: {note}");
    }
    if !repairs.is_empty() {
        println!(
            "repaired: {} faces, {} boundary loops, {} components, Euler characteristic {}",
            repaired.faces,
            repaired.boundary_loops,
            repaired.components,
            repaired.euler_characteristic
        );
    }
    Ok(())
}
