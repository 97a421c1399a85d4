//! One raw state at a time, as a client deploys a model: the selector's label and the
//! generator's action ([`Agent::act`]), and a deployed step through the deployment rule
//! ([`Agent::step`]); inputs are checked, so that a bad length or value is an error and not a
//! wrong action.

use super::Agent;
use crate::algo::hysteresis::Hysteresis;
use crate::algo::samples::argmax;
use crate::error::{DataFault, Error, Result};

/// The selector's and generator's choice for one state.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Raw action (the policy mean, clipped to the task's range).
    pub action: Vec<f32>,
    /// The selector's argmax label.
    pub label: usize,
    /// Label probabilities C(c | s, a_prev).
    pub probabilities: Vec<f32>,
}

/// One deployed step: the [`Decision`] with the label the deployment rule selected, which the
/// generator drove with.
#[derive(Clone, Debug, PartialEq)]
pub struct DeployedStep {
    /// The decision (its `label` is the selector's argmax).
    pub decision: Decision,
    /// The label after hysteresis.
    pub selected: usize,
}

impl Agent {
    /// The selector's label and the generator's mean action for one raw state and previous raw
    /// action; with `drive` the generator acts with that label instead of the argmax (`label`
    /// and `probabilities` still report the selector). Bad lengths and values are errors.
    ///
    /// # Errors
    /// [`Error::Data`] of kind `Shape` for a state, previous action or label of the wrong size,
    /// `NotFinite` for a NaN or infinite input, `OutOfRange` for a label beyond the task's.
    pub fn act(
        &self,
        state: &[f32],
        prev_action: &[f32],
        drive: Option<usize>,
    ) -> Result<Decision> {
        self.act_drawn(state, prev_action, drive, None)
    }

    /// [`Agent::act`] with the onset head's event drawn by the uniform `u` (unless the config
    /// thresholds it).
    ///
    /// # Errors
    /// As [`Agent::act`].
    pub fn act_drawn(
        &self,
        state: &[f32],
        prev_action: &[f32],
        drive: Option<usize>,
        u: Option<f32>,
    ) -> Result<Decision> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        if let Some(c) = drive.filter(|&c| c >= k) {
            return Err(Error::data(
                DataFault::OutOfRange,
                format!("label must be below {k}, got {c}"),
            ));
        }
        if state.len() != sd {
            return Err(Error::data(DataFault::Shape, format!(
                "state must have {sd} values (the observation followed by the history features), got {}",
                state.len()
            )));
        }
        if prev_action.len() != ad {
            return Err(Error::data(
                DataFault::Shape,
                format!(
                    "previous action must have {ad} values, got {}",
                    prev_action.len()
                ),
            ));
        }
        if let Some(i) = state.iter().chain(prev_action).position(|x| !x.is_finite()) {
            return Err(Error::data(
                DataFault::NotFinite,
                format!("input value {i} is not a finite number"),
            ));
        }
        let s = self.normalise(state);
        let probabilities = self.probabilities(&s, prev_action);
        let label = argmax(&probabilities);
        let action = self.actions_drawn(
            &s,
            &[drive.unwrap_or(label)],
            u.map(|u| [u]).as_ref().map(|a| &a[..]),
        );
        Ok(Decision {
            action,
            label,
            probabilities,
        })
    }

    /// One deployed step: the selector's argmax goes through `rule`, and the generator acts with
    /// the label the rule selects.
    ///
    /// # Errors
    /// As [`Agent::act`].
    pub fn step(
        &self,
        rule: &mut Hysteresis,
        state: &[f32],
        prev_action: &[f32],
    ) -> Result<DeployedStep> {
        self.step_commanded(rule, state, prev_action, None)
    }

    /// [`Agent::step`], the generator told `command` instead of the rule's label where given:
    /// the selector and its rule still run, so the step says what it would have chosen.
    ///
    /// # Errors
    /// As [`Agent::act`], and for a command that is not a label.
    pub fn step_commanded(
        &self,
        rule: &mut Hysteresis,
        state: &[f32],
        prev_action: &[f32],
        command: Option<usize>,
    ) -> Result<DeployedStep> {
        self.step_drawn(rule, state, prev_action, command, None)
    }

    /// [`Agent::step_commanded`] with the onset head's event drawn by the uniform `u` (unless
    /// the config thresholds it).
    ///
    /// # Errors
    /// As [`Agent::act`].
    pub fn step_drawn(
        &self,
        rule: &mut Hysteresis,
        state: &[f32],
        prev_action: &[f32],
        command: Option<usize>,
        u: Option<f32>,
    ) -> Result<DeployedStep> {
        let d = self.act_drawn(state, prev_action, command, u)?;
        let selected = rule.update(d.label);
        if command.is_some() {
            return Ok(DeployedStep {
                decision: d,
                selected,
            });
        }
        let decision = if selected == d.label {
            d
        } else {
            let u = u.map(|u| [u]);
            Decision {
                action: self.actions_drawn(
                    &self.normalise(state),
                    &[selected],
                    u.as_ref().map(|a| &a[..]),
                ),
                ..d
            }
        };
        Ok(DeployedStep { decision, selected })
    }
}
