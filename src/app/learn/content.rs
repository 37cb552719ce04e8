//! The walkthrough's steps and the lessons: their order, titles, text and formulas.

use crate::app::worker::Source;
use crate::generate::BuiltIn;

/// The walkthrough's steps, in teaching order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// The cells and their links.
    Cells,
    /// The seed face.
    Seed,
    /// The labelling's breadth-first wave.
    Wave,
    /// The lower triangle and the frame.
    Frame,
    /// The zweibein.
    Zweibein,
    /// The torsion condition.
    Torsion,
    /// The link angles.
    Links,
    /// The plaquette holonomy.
    Plaquette,
    /// The curvature R.
    Curvature,
    /// Gauss–Bonnet over the whole surface.
    GaussBonnet,
}

impl Step {
    /// Every step, in order.
    pub const ALL: [Step; 10] = [
        Step::Cells,
        Step::Seed,
        Step::Wave,
        Step::Frame,
        Step::Zweibein,
        Step::Torsion,
        Step::Links,
        Step::Plaquette,
        Step::Curvature,
        Step::GaussBonnet,
    ];

    /// Its position in [`Step::ALL`].
    pub fn index(self) -> usize {
        Step::ALL.iter().position(|&s| s == self).unwrap_or(0)
    }

    /// The step after it.
    pub fn next(self) -> Option<Step> {
        Step::ALL.get(self.index() + 1).copied()
    }

    /// The step before it.
    pub fn previous(self) -> Option<Step> {
        self.index().checked_sub(1).map(|i| Step::ALL[i])
    }

    /// Its title.
    pub fn title(self) -> &'static str {
        match self {
            Step::Cells => "Quads and cells",
            Step::Seed => "Seed and orientation",
            Step::Wave => "The labelling wave",
            Step::Frame => "Lower triangle, E₁, E₂ and the frame",
            Step::Zweibein => "Zweibein and metric",
            Step::Torsion => "The torsion condition",
            Step::Links => "The two link angles",
            Step::Plaquette => "The plaquette and its holonomy Φ",
            Step::Curvature => "Curvature R = 4 sin(Φ/2)/A",
            Step::GaussBonnet => "Gauss–Bonnet over the whole surface",
        }
    }

    /// What it shows, in words.
    pub fn explanation(self) -> &'static str {
        match self {
            Step::Cells => "Every quad of the mesh is a cell n of the discrete manifold. Two cells that share an edge form a link (a dual edge, drawn between their centres); the loop of cells around a vertex is a plaquette. Curvature will be read off how a frame turns around a plaquette.",
            Step::Seed => "The labelling starts at a seed face, which gets (n1, n2) = (1, 1), with an orientation (anticlockwise or clockwise) and a start edge: the seed's bottom (−n2) side. The arrows show +n1 (red) and +n2 (green) on the seed.",
            Step::Wave => "A breadth-first wave carries the labels outward: crossing a cell's right edge gives (n1 + 1, n2), its top edge (n1, n2 + 1), and the shared edge becomes the neighbour's left (or bottom) edge. Around a vertex of valence ≠ 4 the wave meets itself with other labels: the first label stays and the clash is counted — it is the holonomy of the labelling itself.",
            Step::Frame => "In its own labelling, cell n has corners A (bottom-left), B (bottom-right), C (top-left) and D (top-right). The lower triangle ABC spans the lattice vectors E₁ = B − A (along n1) and E₂ = C − A (along n2). The frame is the paper's simplest choice, the triangular gauge: N normal to the triangle, t₂ along E₂, t₁ = t₂ × N.",
            Step::Zweibein => "The zweibein is the lattice vectors in the cell's frame, e_μ^a = E_μ · t_a; the triangular gauge makes e₂¹ = 0. The metric follows without the frame: g_μν = e_μ^a e_ν^a = E_μ · E_ν. On a height field sampled on an axis-aligned grid the paper's (x, y)-chart form equals E_μ/h.",
            Step::Torsion => "No torsion: the quad must close when its right edge is carried from n+1's frame and its top edge from n+2's frame into n's frame. That is two equations for the two link angles of the cell. Dim arrows: the neighbours' edges read in n's frame as they are; bright: after the rotations Rot(θ₁), Rot(θ₂) — they meet at D.",
            Step::Links => "The two roots are the spin connection on the links n ← n+1 and n ← n+2: θ₁ turns n+1's frame into n's, θ₂ turns n+2's. Of the closed form's two roots, the one nearest the Levi-Civita reference (unfolding the neighbour about the shared edge) is the continuum branch.",
            Step::Plaquette => "Carry a vector around the plaquette n → n+1 → n+1+2 → n+2 → n, turning it by each link's angle. It comes back rotated by the holonomy Φ(n): the curvature enclosed. White: where it started; magenta: where it comes back.",
            Step::Curvature => "The paper's curvature of the cell: R(n) ℓ₁ℓ₂ = 4 sin(Φ/2) with the cell's area A = |E₁ × E₂| for ℓ₁ℓ₂, calibrated so that the unit sphere gives R = 2. K = R/2. It is first order: the error halves with the spacing.",
            Step::GaussBonnet => "Summing the holonomy around every vertex (the holonomy method: four solves per face, any valence) gives exactly 2π χ, the discrete Gauss–Bonnet theorem: the total curvature is topological. Orange: labelling clashes; yellow crosses: irregular vertices.",
        }
    }

    /// Its formula.
    pub fn formula(self) -> &'static str {
        match self {
            Step::Cells => "cell n = quad    link = (n, n′) sharing an edge    plaquette = cells around a vertex",
            Step::Seed => "(n1, n2)(seed) = (1, 1)    −2: s    +1: s ± 1    +2: s ± 2    −1: s ± 3   (mod 4)",
            Step::Wave => "right: (n1 + 1, n2)    top: (n1, n2 + 1)    left: (n1 − 1, n2)    bottom: (n1, n2 − 1)",
            Step::Frame => "E₁ = B − A    E₂ = C − A    N = E₁×E₂ / |E₁×E₂|    t₂ = E₂/|E₂|    t₁ = t₂ × N",
            Step::Zweibein => "e_μ^a = E_μ · t_a    g_μν = e_μ^a e_ν^a = E_μ · E_ν    e₂¹ = 0",
            Step::Torsion => "Rot(θ₁) e₂(n+1) − e₂(n) = Rot(θ₂) e₁(n+2) − e₁(n)   ⇔   Rot(θ₁) u = w + Rot(θ₂) v",
            Step::Links => "Rot(θ) = [[cos θ, sin θ], [−sin θ, cos θ]]    θ_μ(n) = ℓ^μ ω_μ(n)",
            Step::Plaquette => "Φ(n) = θ₁(n) + θ₂(n+1) − θ₁(n+2) − θ₂(n)",
            Step::Curvature => "R(n) = 4 sin(Φ(n)/2) / A(n)    A = |E₁ × E₂|    K = R/2",
            Step::GaussBonnet => "Σ_v Φ_v = 2π χ",
        }
    }
}

/// A preset: a surface, a step and what the view shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lesson {
    /// The sphere lesson.
    Sphere,
    /// The torus lesson.
    Torus,
    /// The saddle lesson.
    Saddle,
    /// The peaks lesson.
    Peaks,
}

impl Lesson {
    /// Every lesson.
    pub const ALL: [Lesson; 4] = [Lesson::Sphere, Lesson::Torus, Lesson::Saddle, Lesson::Peaks];

    /// Its title.
    pub fn title(self) -> &'static str {
        match self {
            Lesson::Sphere => "Sphere: positive curvature, 8 irregular vertices and their clashes",
            Lesson::Torus => "Torus: negative inside, positive outside, total zero",
            Lesson::Saddle => "Saddle: negative curvature",
            Lesson::Peaks => "Peaks: the paper's example, with its XY level plot",
        }
    }

    /// The surface it opens.
    pub fn source(self) -> Source {
        match self {
            Lesson::Sphere => Source::Builtin(BuiltIn::Sphere, 6),
            Lesson::Torus => Source::Builtin(BuiltIn::Torus, 16),
            Lesson::Saddle => Source::Builtin(BuiltIn::Saddle, 24),
            Lesson::Peaks => Source::Builtin(BuiltIn::Peaks, 100),
        }
    }

    /// The step it opens at.
    pub fn step(self) -> Step {
        match self {
            Lesson::Sphere => Step::Wave,
            Lesson::Torus => Step::GaussBonnet,
            Lesson::Saddle => Step::Curvature,
            Lesson::Peaks => Step::Curvature,
        }
    }
}
