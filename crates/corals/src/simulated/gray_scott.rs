//! Gray-Scott reaction-diffusion on a mesh's vertex graph (edges of the mesh are the graph's
//! edges; the Laplacian at a vertex is the sum of its neighbours' differences from it):
//!
//! ```text
//! dA/dt = rA lap(A) - A B^2 + f (1 - A)
//! dB/dt = rB lap(B) + A B^2 - (f + k) B
//! ```
//!
//! A is the substrate, fed at rate f; B the catalyst, removed at rate f + k. Forward Euler,
//! every vertex updated from the previous step's values, so the result does not depend on
//! the thread count.

use rayon::prelude::*;

/// Neighbour lists in one flat array: vertex `i`'s are `list[start[i]..start[i + 1]]`.
pub struct Graph {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Graph {
    pub fn of_triangles(vertices: usize, triangles: &[[u32; 3]]) -> Graph {
        let edges = super::sheet::edge_faces(triangles);
        let (around, _) = super::sheet::neighbours(vertices, &edges);
        let mut start = vec![0u32];
        let mut list = Vec::new();
        for ring in around {
            list.extend(ring);
            start.push(list.len() as u32);
        }
        Graph { start, list }
    }

    pub fn vertices(&self) -> usize {
        self.start.len() - 1
    }

    pub fn around(&self, i: usize) -> &[u32] {
        &self.list[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// `field` blended towards its neighbours' mean by `amount` (0..1), once.
    pub fn smoothed(&self, field: &[f32], amount: f32) -> Vec<f32> {
        (0..self.vertices())
            .map(|i| {
                let ring = self.around(i);
                let mean = ring.iter().map(|&j| field[j as usize]).sum::<f32>() / ring.len().max(1) as f32;
                field[i] + amount * (mean - field[i])
            })
            .collect()
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub diffusion_a: f32,
    pub diffusion_b: f32,
    pub feed: f32,
    pub kill: f32,
    pub step_size: f32,
}

impl Rates {
    /// The time step, cut where explicit diffusion over `max_degree` neighbours would blow up.
    fn stable_step(&self, max_degree: usize) -> f32 {
        let fastest = self.diffusion_a.max(self.diffusion_b) * 2.0 * max_degree as f32;
        self.step_size.min(1.0 / fastest.max(1e-6))
    }
}

/// Runs `steps` steps from A = 1 everywhere and the given B; returns A and B.
pub fn simulate(graph: &Graph, rates: &Rates, b: Vec<f32>, steps: u32) -> (Vec<f32>, Vec<f32>) {
    let n = graph.vertices();
    let max_degree = (0..n).map(|i| graph.around(i).len()).max().unwrap_or(1);
    let dt = rates.stable_step(max_degree);
    // Both fields side by side: one gather per neighbour.
    let mut state: Vec<[f32; 2]> = b.into_iter().map(|b| [1.0, b]).collect();
    let mut next = state.clone();
    for _ in 0..steps {
        next.par_chunks_mut(1024).enumerate().for_each(|(chunk, out)| {
            for (k, o) in out.iter_mut().enumerate() {
                let i = chunk * 1024 + k;
                let [a, b] = state[i];
                let ring = graph.around(i);
                let (mut sa, mut sb) = (0.0f32, 0.0f32);
                for &j in ring {
                    let [aj, bj] = state[j as usize];
                    sa += aj;
                    sb += bj;
                }
                let degree = ring.len() as f32;
                let reaction = a * b * b;
                // Both concentrations live in 0..1; clamping keeps a large step from running away
                // through the reaction term, which the diffusion bound does not cover.
                let da = rates.diffusion_a * (sa - degree * a) - reaction + rates.feed * (1.0 - a);
                let db = rates.diffusion_b * (sb - degree * b) + reaction - (rates.feed + rates.kill) * b;
                o[0] = (a + dt * da).clamp(0.0, 1.0);
                o[1] = (b + dt * db).clamp(0.0, 1.0);
            }
        });
        std::mem::swap(&mut state, &mut next);
    }
    state.into_iter().map(|[a, b]| (a, b)).unzip()
}
