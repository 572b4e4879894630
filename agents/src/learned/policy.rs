//! A trained policy at run time: the actors acting deterministically (no exploration noise),
//! composed with their demonstrator when they were trained as its correction. A checkpoint
//! or an exported policy folder loads into one ([`super::checkpoint::Loaded::policy_for`]).

use candle_core::{Device, Tensor};

use super::architecture::Net;
use super::compose::Composer;
use super::config::{Algorithm, Decoding, GuideConfig, GuideMode};
use super::guide::compose_residual;
use crate::Policy;

/// Trained actors acting deterministically (no exploration noise).
pub struct LearnedPolicy {
    actors: Vec<Net>,
    /// Each actor's outputs for the next act, set by batched evaluation ([`crate::Actors`]).
    preset: Vec<Option<Vec<f32>>>,
    name: String,
    /// What turns residual actors' corrections into actions.
    guide: Option<RunGuide>,
}

/// The demonstrator a residual actor corrects, at run time.
enum RunGuide {
    /// [`GuideMode::Residual`]: the demonstrator's actions, corrected value by value.
    Residual {
        demonstrator: Box<dyn Policy>,
        scale: f64,
        actions: Vec<Vec<f32>>,
    },
    /// [`GuideMode::Priority`] or [`Decoding::Ranked`]: the actors' outputs are for the
    /// composer.
    Composed {
        composer: Box<Composer>,
        corrections: Vec<Vec<f32>>,
    },
}

impl LearnedPolicy {
    /// A policy from actors (one per agent, in the environment's agent order) trained by
    /// `algorithm` with `guide` (a residual actor's demonstrator comes back to life here),
    /// their outputs decoded as `decoding` says.
    pub fn new(
        actors: Vec<Net>,
        algorithm: Algorithm,
        guide: Option<&GuideConfig>,
        decoding: Decoding,
    ) -> LearnedPolicy {
        let algo = format!("{algorithm:?}").to_lowercase();
        let composed = Composer::of(guide, decoding).map(|composer| RunGuide::Composed {
            composer: Box::new(composer),
            corrections: Vec::new(),
        });
        let run_guide = composed.or_else(|| {
            guide
                .filter(|g| g.mode == GuideMode::Residual)
                .map(|g| RunGuide::Residual {
                    demonstrator: g.demonstrator.policy(),
                    scale: g.residual_scale,
                    actions: Vec::new(),
                })
        });
        let name = match (&run_guide, guide, decoding) {
            (_, _, Decoding::Ranked) => format!("{algo}-ranked"),
            (Some(RunGuide::Residual { .. }), Some(g), _) => {
                format!("{algo}+{:?}", g.demonstrator)
            }
            (Some(RunGuide::Composed { .. }), Some(g), _) => {
                format!("{algo}+{:?}-priority", g.demonstrator)
            }
            _ => algo,
        };
        LearnedPolicy {
            preset: vec![None; actors.len()],
            actors,
            name: name.to_lowercase(),
            guide: run_guide,
        }
    }
}

impl crate::Actors for LearnedPolicy {
    fn nets(&self) -> &[Net] {
        &self.actors
    }

    fn set_outputs(&mut self, agent: usize, outputs: &[f32]) {
        if let Some(p) = self.preset.get_mut(agent) {
            *p = Some(outputs.to_vec());
        }
    }
}

impl Policy for LearnedPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.preset.iter_mut().for_each(|p| *p = None);
        match self.guide.as_mut() {
            Some(RunGuide::Residual { demonstrator, .. }) => demonstrator.reset(seed),
            Some(RunGuide::Composed { composer, .. }) => composer.reset(seed),
            None => {}
        }
    }

    fn fix_full_power(&mut self) {
        match self.guide.as_mut() {
            Some(RunGuide::Residual { demonstrator, .. }) => demonstrator.fix_full_power(),
            Some(RunGuide::Composed { composer, .. }) => composer.fix_full_power(),
            None => {}
        }
    }

    fn solve_counts(&self) -> Option<crate::optimiser::SolveCounts> {
        match self.guide.as_ref() {
            Some(RunGuide::Residual { demonstrator, .. }) => demonstrator.solve_counts(),
            Some(RunGuide::Composed { composer, .. }) => composer.solve_counts(),
            None => None,
        }
    }

    fn actors(&mut self) -> Option<&mut dyn crate::Actors> {
        Some(self)
    }

    fn act(&mut self, env: &ntnsim_env::Env, actions: &mut [Vec<f32>]) {
        match self.guide.as_mut() {
            Some(RunGuide::Residual {
                demonstrator,
                actions: demo,
                ..
            }) => {
                if demo.len() != actions.len() {
                    *demo = actions.to_vec();
                }
                demonstrator.act(env, demo);
            }
            Some(RunGuide::Composed { corrections, .. }) if corrections.len() != actions.len() => {
                *corrections = actions.to_vec();
            }
            _ => {}
        }
        let outputs = match self.guide.as_mut() {
            Some(RunGuide::Composed { corrections, .. }) => &mut corrections[..],
            _ => &mut *actions,
        };
        let actors = self.actors.iter().zip(&mut self.preset);
        for (i, ((actor, preset), out)) in actors.zip(outputs.iter_mut()).enumerate() {
            // Sizes were checked against the environment when the checkpoint was loaded.
            let y = preset.take().map(Ok).unwrap_or_else(|| {
                let obs = &env.observations()[i];
                Tensor::from_vec(obs.clone(), (1, obs.len()), &Device::Cpu)
                    .and_then(|x| actor.forward(&x))
                    .and_then(|y| y.flatten_all())
                    .and_then(|y| y.to_vec1::<f32>())
            });
            match y {
                Ok(v) if v.len() == out.len() => out.copy_from_slice(&v),
                _ => out.fill(0.0),
            }
        }
        match self.guide.as_mut() {
            Some(RunGuide::Residual {
                scale,
                actions: demo,
                ..
            }) => {
                for (out, d) in actions.iter_mut().zip(demo.iter()) {
                    compose_residual(d, *scale, out);
                }
            }
            Some(RunGuide::Composed {
                composer,
                corrections,
            }) => composer.compose(env, corrections, actions),
            None => {}
        }
    }
}
