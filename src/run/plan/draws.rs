//! How a plan's cases draw their random parameters: each from its own generator, or
//! from a quasi-random design over the random parameters (Sobol's sequence, a Latin
//! hypercube), or given outright (the search's candidates).

use super::params::{CaseParams, ControllerParam, PerParameter};
use crate::sampling::{Latin, Sobol};
use crate::scenario::{Param, Sampler};
use std::sync::Arc;

/// Where a plan's cases get their random parameters.
#[derive(Clone, Debug)]
pub enum Draws {
    /// From each case's own generator.
    Random,
    /// Point `j` of a design in the random parameters' unit cube, for the `j`-th case
    /// of each grid cell.
    Design(Arc<Design>),
    /// Case `i` is the `i`-th point (a search's candidates).
    Points(Arc<Vec<CaseParams>>),
}

/// A quasi-random design.
#[derive(Debug)]
pub enum Design {
    /// Sobol's sequence.
    Sobol(Sobol),
    /// A Latin hypercube.
    Latin(Latin),
}

impl Design {
    /// Point `j`.
    pub fn point(&self, j: usize) -> Vec<f64> {
        match self {
            Design::Sobol(s) => s.point(j as u64),
            Design::Latin(l) => l.point(j),
        }
    }
}

impl Draws {
    /// The draws of `sampler` for `points` cases of each grid cell (a Latin hypercube
    /// needs their number), `seed` its randomness, over the random ones of `params`, then
    /// of `controller`.
    pub fn of(
        sampler: Sampler,
        (params, controller): (&PerParameter<Param>, &[ControllerParam]),
        points: usize,
        seed: u64,
    ) -> Self {
        let scenario = params.iter().filter(|(_, p)| p.is_random()).count();
        let dims = scenario + controller.iter().filter(|c| c.param.is_random()).count();
        match sampler {
            Sampler::Random => Draws::Random,
            Sampler::Sobol => Draws::Design(Arc::new(Design::Sobol(Sobol::new(dims, Some(seed))))),
            Sampler::LatinHypercube => Draws::Design(Arc::new(Design::Latin(Latin::new(
                points.max(1),
                dims,
                seed,
            )))),
        }
    }
}

/// The parameters of the case whose design point is `u` and grid cell `cell` (each
/// grid parameter's index, first fastest, the controller's last), every random parameter
/// at its quantile of `u`'s next coordinate, the controller's last.
pub(super) fn at_point(
    (params, controller): (&PerParameter<Param>, &[ControllerParam]),
    grid_sizes: &PerParameter<usize>,
    u: &[f64],
    mut cell: usize,
) -> CaseParams {
    let mut next = u.iter();
    let mut quantile = |param: &Param| {
        let u = next.next().copied().unwrap_or(0.5);
        param.quantile(u).unwrap_or_else(|| param.centre())
    };
    let case = CaseParams::from_fn(|p| {
        let size = grid_sizes[p];
        let k = cell % size;
        cell /= size;
        let param = &params[p];
        match param.grid() {
            Some(g) => g[k % g.len()],
            None if param.is_random() => quantile(param),
            None => param.centre(),
        }
    });
    case.with_controller(controller.len(), |k| {
        let c = &controller[k];
        let size = c.grid_size();
        let k = cell % size;
        cell /= size;
        match c.param.grid() {
            Some(g) => g[k],
            None => quantile(&c.param),
        }
    })
}
