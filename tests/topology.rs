//! Quad topology: invariants on every built-in surface, and every topology error.

use glam::DVec3;
use zweibein::generate::{cube_sphere, BuiltIn};
use zweibein::mesh::QuadMesh;
use zweibein::topology::{FaceId, HalfedgeId, Topology, TopologyError};

fn expected_chi(kind: BuiltIn) -> i64 {
    match kind {
        BuiltIn::Sphere
        | BuiltIn::DelaunaySphere
        | BuiltIn::DelaunayEllipsoid
        | BuiltIn::JitteredSphere
        | BuiltIn::QuadRemesh => 2,
        BuiltIn::Torus | BuiltIn::Cylinder | BuiltIn::BumpyTorus | BuiltIn::JitteredTorus => 0,
        _ => 1,
    }
}

#[test]
fn invariants_hold_on_every_builtin_surface() {
    for kind in BuiltIn::ALL {
        for res in [kind.min_resolution(), 7, 12] {
            let s = kind.generate(res);
            assert_eq!(s.mesh.faces.len(), kind.faces(res), "{kind:?} {res}");
            let t = Topology::build(&s.mesh).unwrap();
            let name = &s.name;
            assert_eq!(
                t.reoriented_faces, 0,
                "{name}: generated faces are consistent"
            );
            for h in HalfedgeId::all(t.num_halfedges()) {
                // The face loop closes, and consecutive half-edges meet.
                assert_eq!(h.next().next().next().next(), h);
                assert_eq!(t.head(h), t.tail(h.next()), "{name}");
                if let Some(tw) = t.twin(h) {
                    assert_eq!(t.twin(tw), Some(h), "{name}: twin(twin(h)) = h");
                    assert_ne!(tw.face(), h.face());
                    assert_eq!((t.tail(tw), t.head(tw)), (t.head(h), t.tail(h)));
                }
            }
            let v = t.num_used_vertices() as i64;
            let e = t.num_edges as i64;
            let f = t.num_faces() as i64;
            assert_eq!(v - e + f, expected_chi(kind), "{name}: V − E + F");
            assert_eq!(t.euler_characteristic(), expected_chi(kind), "{name}");
            assert_eq!(t.num_components(), 1, "{name}");
            let loops = match kind {
                BuiltIn::Sphere
                | BuiltIn::Torus
                | BuiltIn::DelaunaySphere
                | BuiltIn::DelaunayEllipsoid
                | BuiltIn::BumpyTorus
                | BuiltIn::JitteredSphere
                | BuiltIn::JitteredTorus
                | BuiltIn::QuadRemesh => 0,
                BuiltIn::Cylinder => 2,
                _ => 1,
            };
            assert_eq!(t.num_boundary_loops, loops, "{name}: boundary loops");
            // Each vertex ring visits each incident face once, and sums valences to 4F.
            let total: usize = t.vertex_ids().map(|v| t.valence(v)).sum();
            assert_eq!(total, 4 * t.num_faces(), "{name}");
        }
    }
}

#[test]
fn cube_sphere_has_exactly_eight_valence_three_vertices() {
    for k in [1, 2, 5, 16] {
        let s = cube_sphere(k);
        assert_eq!(s.mesh.faces.len(), 6 * k * k);
        assert_eq!(s.mesh.positions.len(), 6 * k * k + 2);
        let t = Topology::build(&s.mesh).unwrap();
        let irregular = t.irregular_interior_vertices();
        assert_eq!(irregular.len(), 8, "k={k}");
        for v in irregular {
            assert_eq!(t.valence(v), 3);
            // They are the cube's corners: |x| = |y| = |z| = 1/√3.
            let p = s.mesh.positions[v.index()];
            let c = 1.0 / 3f64.sqrt();
            assert!((p.abs() - DVec3::splat(c)).length() < 1e-12, "{p}");
        }
        let (interior, boundary) = t.irregular_vertices();
        assert_eq!(interior, vec![(3, 8)]);
        assert!(boundary.is_empty());
    }
}

#[test]
fn vertex_rings_run_anticlockwise_seen_from_outside() {
    let s = cube_sphere(4);
    let t = Topology::build(&s.mesh).unwrap();
    for v in t.vertex_ids() {
        let p = s.mesh.positions[v.index()];
        let dirs: Vec<DVec3> = t
            .vertex_ring(v)
            .map(|h| s.mesh.positions[t.head(h).index()] - p)
            .collect();
        for i in 0..dirs.len() {
            let turn = dirs[i].cross(dirs[(i + 1) % dirs.len()]);
            assert!(turn.dot(p) > 0.0, "vertex {v}: ring turns clockwise");
        }
    }
}

#[test]
fn plane_grid_corners_and_edges_are_irregular_boundary_vertices() {
    let s = BuiltIn::Plane.generate(5);
    let t = Topology::build(&s.mesh).unwrap();
    let (interior, boundary) = t.irregular_vertices();
    assert!(interior.is_empty());
    assert_eq!(boundary, vec![(1, 4)]);
    assert_eq!(t.num_boundary_edges, 16);
}

fn square_grid(n: usize) -> QuadMesh {
    BuiltIn::Plane.generate(n).mesh
}

#[test]
fn flipped_faces_are_reoriented_with_a_note() {
    let s = cube_sphere(6);
    let mut mesh = s.mesh.clone();
    for f in [3usize, 50, 51, 140] {
        let [a, b, c, d] = mesh.faces[f];
        mesh.faces[f] = [a, d, c, b];
    }
    let t = Topology::build(&mesh).unwrap();
    assert_eq!(t.reoriented_faces, 4);
    assert!(t.notes.iter().any(|n| n.contains("reoriented 4 faces")));
    // The majority winding wins: the result is the generated (outward) orientation.
    let original = Topology::build(&s.mesh).unwrap();
    for f in 0..mesh.faces.len() {
        let (a, b) = (t.faces[f], original.faces[f]);
        let rotations: Vec<[u32; 4]> = (0..4)
            .map(|r| [b[r], b[(r + 1) % 4], b[(r + 2) % 4], b[(r + 3) % 4]])
            .collect();
        assert!(rotations.contains(&a), "face {f}: {a:?} vs {b:?}");
    }
    assert_eq!(t.euler_characteristic(), 2);
}

#[test]
fn a_mobius_strip_is_refused_as_non_orientable() {
    // A strip of 8 quads whose ends are glued with a half twist.
    let n = 8;
    let mut positions = Vec::new();
    for i in 0..n {
        let u = std::f64::consts::TAU * i as f64 / n as f64;
        for s in [-0.3, 0.3] {
            let w = s * (u / 2.0).cos();
            let r = 1.0 + s * (u / 2.0).cos();
            positions.push(DVec3::new(
                r * u.cos(),
                r * u.sin(),
                w + s * (u / 2.0).sin(),
            ));
        }
    }
    let mut faces = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i as u32, 2 * i as u32 + 1);
        let (c, d) = if i + 1 < n {
            (2 * (i + 1) as u32, 2 * (i + 1) as u32 + 1)
        } else {
            (1, 0) // the half twist
        };
        faces.push([a, c, d, b]);
    }
    match Topology::build(&QuadMesh { positions, faces }) {
        Err(e @ TopologyError::NonOrientable { .. }) => {
            assert!(e.to_string().contains("not orientable"), "{e}")
        }
        other => panic!("expected NonOrientable, got {other:?}"),
    }
}

#[test]
fn non_manifold_edge_names_its_faces() {
    // A fin on the interior edge (1, 4), which faces 0 and 1 already share.
    let mut mesh = square_grid(3); // 4 quads, vertices 0..9
    let a = mesh.positions.len() as u32;
    mesh.positions.push(DVec3::new(0.0, 0.0, 1.0));
    mesh.positions.push(DVec3::new(0.0, 1.0, 1.0));
    mesh.faces.push([1, 4, a + 1, a]);
    match Topology::build(&mesh) {
        Err(e @ TopologyError::NonManifoldEdge { a: 1, b: 4, .. }) => {
            let TopologyError::NonManifoldEdge { faces, .. } = &e else {
                unreachable!()
            };
            let mut faces = faces.clone();
            faces.sort();
            assert_eq!(faces, vec![0, 1, 4]);
            assert!(e.to_string().contains("(1, 4)"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // Two extra faces on a boundary edge: three in all.
    let mut mesh = square_grid(3);
    let a = mesh.positions.len() as u32;
    mesh.positions.push(DVec3::new(0.0, 0.0, 1.0));
    mesh.positions.push(DVec3::new(1.0, 0.0, 1.0));
    mesh.positions.push(DVec3::new(0.0, -2.0, 0.0));
    mesh.positions.push(DVec3::new(-1.0, -2.0, 0.0));
    mesh.faces.push([0, 1, a + 1, a]);
    mesh.faces.push([1, 0, a + 3, a + 2]);
    let r = Topology::build(&mesh);
    assert!(
        matches!(
            r,
            Err(TopologyError::NonManifoldEdge { ref faces, .. }) if faces.len() == 3
        ),
        "{r:?}"
    );
}
#[test]
fn of_several_non_manifold_edges_the_one_at_the_lowest_vertex_is_named() {
    // 120 × 120 quads: the pairing matches its buckets in parallel ranges of vertices, and
    // fins on two interior edges far apart fall in different ranges; the fault named is
    // the one at the lowest vertex, whichever face comes first in the file.
    let mut mesh = square_grid(121);
    let m = 121u32;
    for (a, b) in [(100 * m + 5, 101 * m + 5), (1, 1 + m)] {
        let top = mesh.positions.len() as u32;
        mesh.positions.push(DVec3::new(0.0, 0.0, 1.0));
        mesh.positions.push(DVec3::new(0.0, 1.0, 1.0));
        mesh.faces.push([a, b, top + 1, top]);
    }
    match Topology::build(&mesh) {
        Err(TopologyError::NonManifoldEdge { a, b, faces }) => {
            assert_eq!((a, b), (1, 1 + m));
            assert_eq!(faces.len(), 3);
            assert!(faces.contains(&(mesh.faces.len() - 1)), "{faces:?}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn repeated_vertex_zero_area_and_out_of_range_are_named() {
    let mut mesh = square_grid(3);
    mesh.faces[2] = [0, 1, 1, 3];
    assert_eq!(
        Topology::build(&mesh).unwrap_err(),
        TopologyError::RepeatedVertex { face: 2, vertex: 1 }
    );

    let mut mesh = square_grid(3);
    let n = mesh.positions.len() as u32;
    mesh.positions
        .extend([DVec3::ZERO, DVec3::X, DVec3::X * 2.0, DVec3::X * 3.0]);
    mesh.faces.push([n, n + 1, n + 2, n + 3]);
    let e = Topology::build(&mesh).unwrap_err();
    assert_eq!(e, TopologyError::ZeroArea { face: 4 });
    assert!(e.to_string().contains("face 4"));

    let mut mesh = square_grid(3);
    mesh.faces[1][3] = 99;
    assert!(matches!(
        Topology::build(&mesh),
        Err(TopologyError::VertexOutOfRange {
            face: 1,
            vertex: 99,
            ..
        })
    ));

    assert_eq!(
        Topology::build(&QuadMesh::default()).unwrap_err(),
        TopologyError::Empty
    );
}

/// The zero-area test gives the same verdict at every power-of-two scale of the
/// coordinates, from far below 1 to far above (its quick path at the mesh's own scale and
/// its careful path at a unit scale agree): a collinear quad is refused, a needle of aspect
/// 1e-9 is kept.
#[test]
fn zero_area_is_judged_alike_at_every_scale() {
    for k in (-1000..=1000).step_by(50) {
        let s = 2f64.powi(k);
        let mut mesh = square_grid(3);
        let n = mesh.positions.len() as u32;
        let line = [DVec3::ZERO, DVec3::X, DVec3::X * 2.0, DVec3::X * 3.0];
        let needle = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(1.0, 1e-9, 0.0),
            DVec3::new(0.0, 1e-9, 0.0),
        ];
        mesh.positions.extend(line.iter().chain(&needle));
        mesh.faces.push([n, n + 1, n + 2, n + 3]);
        mesh.faces.push([n + 4, n + 5, n + 6, n + 7]);
        let scaled = |mesh: &QuadMesh| QuadMesh {
            positions: mesh.positions.iter().map(|p| *p * s).collect(),
            faces: mesh.faces.clone(),
        };
        assert_eq!(
            Topology::build(&scaled(&mesh)).unwrap_err(),
            TopologyError::ZeroArea { face: 4 },
            "2^{k}"
        );
        mesh.faces.remove(4);
        assert!(Topology::build(&scaled(&mesh)).is_ok(), "2^{k}");
    }
}

#[test]
fn bowtie_vertex_is_refused() {
    // Two quads touching at one vertex only.
    let positions = vec![
        DVec3::new(0., 0., 0.),
        DVec3::new(1., 0., 0.),
        DVec3::new(1., 1., 0.),
        DVec3::new(0., 1., 0.),
        DVec3::new(2., 1., 0.),
        DVec3::new(2., 2., 0.),
        DVec3::new(1., 2., 0.),
    ];
    let faces = vec![[0, 1, 2, 3], [2, 4, 5, 6]];
    assert!(matches!(
        Topology::build(&QuadMesh { positions, faces }),
        Err(TopologyError::NonManifoldVertex { vertex: 2, .. })
    ));
}

/// A small closed sphere to append to a mesh of `positions`, sharing its vertex `at`: the
/// sphere's other vertices (moved so that its first lies on `at`) and its faces, numbered
/// as in the joined mesh.
fn sphere_sharing(positions: &[DVec3], at: u32) -> (Vec<DVec3>, Vec<[u32; 4]>) {
    let sphere = cube_sphere(3).mesh;
    let shift = positions[at as usize] - sphere.positions[0];
    let n = positions.len() as u32;
    let other = |v: u32| if v == 0 { at } else { n + v - 1 };
    (
        sphere.positions[1..].iter().map(|p| *p + shift).collect(),
        sphere.faces.iter().map(|f| f.map(other)).collect(),
    )
}

/// Of several vertices with more than one fan, the lowest is named, wherever the faces
/// that reach it stand: two closed spheres sharing vertex 5 (two closed fans there, no
/// boundary edge to tell), and a bow-tie at a higher vertex whose faces come first.
#[test]
fn lowest_non_manifold_vertex_is_named() {
    let a = cube_sphere(3).mesh;
    let shared = 5u32;
    let (b_positions, b_faces) = sphere_sharing(&a.positions, shared);
    let mut positions = a.positions.clone();
    positions.extend(b_positions);
    // The bow-tie's seven vertices, far away, after both spheres'.
    let tie = positions.len() as u32;
    let far = DVec3::splat(10.0);
    positions.extend(
        [
            (0., 0.),
            (1., 0.),
            (1., 1.),
            (0., 1.),
            (2., 1.),
            (2., 2.),
            (1., 2.),
        ]
        .map(|(x, y)| far + DVec3::new(x, y, 0.0)),
    );
    let mut faces = vec![
        [tie, tie + 1, tie + 2, tie + 3],
        [tie + 2, tie + 4, tie + 5, tie + 6],
    ];
    faces.extend(&a.faces);
    faces.extend(b_faces);
    let mesh = QuadMesh { positions, faces };
    assert!(matches!(
        Topology::build(&mesh),
        Err(TopologyError::NonManifoldVertex { vertex, fans: 2 }) if vertex == shared
    ));
    // Without the second sphere's faces (its vertices left unused), the bow-tie's vertex
    // is named.
    let apart = QuadMesh {
        positions: mesh.positions.clone(),
        faces: mesh.faces[..2 + a.faces.len()].to_vec(),
    };
    assert!(matches!(
        Topology::build(&apart),
        Err(TopologyError::NonManifoldVertex { vertex, .. }) if vertex == tie + 2
    ));
}

/// The same on a mesh whose vertices are numbered at random (the random-Delaunay cap: its
/// rings are walked face by face, `Topology::walks_by_faces`): a closed sphere sharing one
/// of its interior vertices, then also a quad hanging at a lower interior vertex.
#[test]
fn lowest_non_manifold_vertex_is_named_when_walking_by_faces() {
    let cap = BuiltIn::DelaunayCap.generate(4000).mesh;
    let topo = Topology::build(&cap).unwrap();
    assert!(topo.walks_by_faces());
    let interior: Vec<u32> = topo
        .vertex_ids()
        .filter(|&v| !topo.is_isolated(v) && !topo.is_boundary_vertex(v))
        .map(|v| v.index() as u32)
        .collect();
    let (low, shared) = (interior[0], interior[interior.len() / 2]);
    let (mut positions, mut faces) = (cap.positions.clone(), cap.faces.clone());
    let (more_positions, more_faces) = sphere_sharing(&positions, shared);
    positions.extend(more_positions);
    faces.extend(more_faces);
    let mesh = QuadMesh { positions, faces };
    assert!(matches!(
        Topology::build(&mesh),
        Err(TopologyError::NonManifoldVertex { vertex, fans: 2 }) if vertex == shared
    ));
    // A second fault at a lower vertex, in a face that comes last: that one is named.
    let QuadMesh {
        mut positions,
        mut faces,
    } = mesh;
    let t = positions.len() as u32;
    let p = positions[low as usize];
    positions.extend([DVec3::X, DVec3::X + DVec3::Z, DVec3::Z].map(|d| p + 0.1 * d));
    faces.push([low, t, t + 1, t + 2]);
    let got = Topology::build(&QuadMesh { positions, faces });
    assert!(
        matches!(got, Err(TopologyError::NonManifoldVertex { vertex, .. }) if vertex == low),
        "{got:?}"
    );
}

#[test]
fn components_and_isolated_vertices_are_counted() {
    let a = cube_sphere(3).mesh;
    let b = BuiltIn::Torus.generate(4).mesh;
    let offset = a.positions.len() as u32;
    let mut mesh = a.clone();
    mesh.positions
        .extend(b.positions.iter().map(|p| *p + DVec3::X * 10.0));
    mesh.faces
        .extend(b.faces.iter().map(|f| f.map(|v| v + offset)));
    mesh.positions.push(DVec3::splat(100.0)); // isolated
    let t = Topology::build(&mesh).unwrap();
    assert_eq!(t.num_components(), 2);
    assert_eq!(t.num_isolated_vertices, 1);
    assert_eq!(t.euler_characteristic(), 2);
    assert_eq!(t.face_component()[0], 0);
    assert_eq!(t.face_component()[a.faces.len()], 1);
    assert_eq!(
        t.across(FaceId(0), 0).map(|(g, _)| t.face_component()[g]),
        Some(0)
    );
    // Half-edge 4 f + k is face f's local edge k.
    assert_eq!(
        (
            HalfedgeId::of(FaceId(0), 0),
            HalfedgeId::of(FaceId(3), 2),
            HalfedgeId::of(FaceId(3), 6)
        ),
        (HalfedgeId(0), HalfedgeId(14), HalfedgeId(14))
    );
}
