//! What a search searches: each uncertain parameter over its support, as one axis of
//! the unit cube. Uniform parameters are searched linearly, log-uniform ones in log,
//! normals within their truncation or a stated number of standard deviations; choices
//! and grids are discrete. Fixed parameters stay as written.

use super::SearchError;
use crate::run::{CaseParams, Parameter, Plan};
use crate::scenario::Param;
use serde::Serialize;

/// How an axis's unit coordinate maps to its parameter's value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Scale {
    /// `lo + x (hi - lo)`.
    Linear(f64, f64),
    /// `lo (hi / lo)^x`.
    Log(f64, f64),
    /// The `floor(x n)`-th of `n` values, in increasing order.
    Values(Vec<f64>),
}

impl Scale {
    /// The value at unit coordinate `x` (clamped into `[0, 1]`).
    pub fn value(&self, x: f64) -> f64 {
        let x = x.clamp(0.0, 1.0);
        match self {
            Scale::Linear(lo, hi) => lo + x * (hi - lo),
            // the ends exactly, which exp(ln) would round
            Scale::Log(lo, _) if x == 0.0 => *lo,
            Scale::Log(_, hi) if x == 1.0 => *hi,
            Scale::Log(lo, hi) => (lo.ln() + x * (hi.ln() - lo.ln())).exp(),
            Scale::Values(v) => v[((x * v.len() as f64) as usize).min(v.len() - 1)],
        }
    }
}

/// Which parameter an axis searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Which {
    /// One of the case's parameters.
    Case(Parameter),
    /// The controller's `k`-th uncertain parameter.
    Controller(usize),
}

/// One searched parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Axis {
    /// Which parameter: its column in `cases.csv`.
    pub parameter: String,
    #[serde(skip)]
    which: Which,
    /// Its scale.
    pub scale: Scale,
}

impl Axis {
    /// The parameter's value in `params`.
    pub fn value_in(&self, params: &CaseParams) -> f64 {
        match self.which {
            Which::Case(p) => params.get(p),
            Which::Controller(k) => params.controller[k],
        }
    }
}

/// The search space: the uncertain parameters' axes, every other parameter as written.
#[derive(Clone, Debug)]
pub struct Space {
    axes: Vec<Axis>,
    base: CaseParams,
}

impl Space {
    /// The space of `plan`'s uncertain parameters, its normals `sigmas` standard
    /// deviations either side of the mean (a truncated normal within its bounds).
    pub fn of(plan: &Plan, sigmas: f64) -> Result<Self, SearchError> {
        let case = plan.params.iter().filter_map(|(param, p)| {
            Some(Axis {
                parameter: param.name().to_string(),
                which: Which::Case(param),
                scale: scale(p, sigmas)?,
            })
        });
        let controller = plan.controller_params.iter().enumerate();
        let controller = controller.filter_map(|(k, p)| {
            Some(Axis {
                parameter: p.column(),
                which: Which::Controller(k),
                scale: scale(&p.param, sigmas)?,
            })
        });
        let axes: Vec<Axis> = case.chain(controller).collect();
        if axes.is_empty() {
            return Err(SearchError::NothingToSearch);
        }
        Ok(Self {
            axes,
            base: plan.nominal_params(),
        })
    }

    /// The axes, in [`Parameter::ALL`] order, then the controller's.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The number of axes.
    pub fn dims(&self) -> usize {
        self.axes.len()
    }

    /// The parameters at unit point `x` (each coordinate clamped into `[0, 1]`).
    pub fn params(&self, x: &[f64]) -> CaseParams {
        let case = CaseParams::from_fn(|q| {
            let on_axis = self
                .axes
                .iter()
                .zip(x)
                .find(|(a, _)| a.which == Which::Case(q));
            on_axis.map_or(self.base.get(q), |(a, &x)| a.scale.value(x))
        });
        let mut params = CaseParams {
            controller: self.base.controller,
            ..case
        };
        for (a, &x) in self.axes.iter().zip(x) {
            if let Which::Controller(k) = a.which {
                params.controller[k] = a.scale.value(x);
            }
        }
        params
    }

    /// The `2^d` corners of the unit cube, in binary order (first axis fastest).
    pub fn corners(&self) -> Vec<Vec<f64>> {
        let d = self.dims();
        (0..1usize << d)
            .map(|k| (0..d).map(|j| ((k >> j) & 1) as f64).collect())
            .collect()
    }
}

/// The scale `p` is searched on; `None` when it takes one value.
fn scale(p: &Param, sigmas: f64) -> Option<Scale> {
    let scale = match p {
        Param::Fixed(_) => return None,
        Param::Uniform(lo, hi) => Scale::Linear(*lo, *hi),
        Param::LogUniform(lo, hi) => Scale::Log(*lo, *hi),
        Param::Normal { mean, std } => Scale::Linear(mean - sigmas * std, mean + sigmas * std),
        Param::TruncatedNormal { lo, hi, .. } => Scale::Linear(*lo, *hi),
        Param::Choice(v) | Param::Grid(v) => values(v.clone()),
        Param::Sweep { .. } => values(p.grid().unwrap_or_default()),
    };
    let (lo, hi) = match &scale {
        Scale::Linear(lo, hi) | Scale::Log(lo, hi) => (*lo, *hi),
        Scale::Values(v) => (v[0], v[v.len() - 1]),
    };
    (lo < hi).then_some(scale)
}

fn values(mut v: Vec<f64>) -> Scale {
    v.sort_by(f64::total_cmp);
    v.dedup();
    Scale::Values(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_map_the_unit_interval_onto_the_support() {
        let log = scale(&Param::LogUniform(1e4, 1e6), 3.0).unwrap();
        assert_eq!(log.value(0.0), 1e4);
        assert!((log.value(0.5) - 1e5).abs() < 1e-9);
        assert_eq!(log.value(1.0), 1e6);
        assert_eq!(log.value(2.0), log.value(1.0), "clamped");
        let normal = scale(
            &Param::Normal {
                mean: 1.0,
                std: 0.1,
            },
            3.0,
        )
        .unwrap();
        assert!((normal.value(0.0) - 0.7).abs() < 1e-15 && (normal.value(1.0) - 1.3).abs() < 1e-15);
        let choice = scale(&Param::Choice(vec![3.0, 1.0, 2.0, 1.0]), 3.0).unwrap();
        assert_eq!(choice, Scale::Values(vec![1.0, 2.0, 3.0]));
        assert_eq!(
            (choice.value(0.0), choice.value(0.5), choice.value(1.0)),
            (1.0, 2.0, 3.0)
        );
        assert_eq!(scale(&Param::Fixed(2.0), 3.0), None);
        assert_eq!(scale(&Param::Uniform(2.0, 2.0), 3.0), None);
    }
}
