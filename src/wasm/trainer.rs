//! `Trainer`: the Triple-GAIL trainer exported to JavaScript (Node and Workers).

use std::cell::{Cell, Ref, RefCell, RefMut};
use std::future::Future;
use std::ops::ControlFlow;
use std::rc::Rc;

use js_sys::Float32Array;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use super::agent::Agent;
use super::convert::{from_js, object_from_js, to_js};
use super::data::DemoSet;
use crate::algo::training::{self, Step};
use crate::algo::TrainConfig;
use crate::choice::{self, Choice};
use crate::error::Error;
use crate::eval::options::EvalOptions;
use crate::eval::tasks::{AnyReport, AnyTrainer, TaskOptions};
use crate::nn::Compute;
use crate::task::highway_state::state_from;
use crate::task::rts::RtsInput;
use crate::task::TaskKind;

/// Trains the selector, generator and discriminator on a `DemoSet` (driving) or on the Mini-RTS
/// demonstrations.
///
/// `new Trainer({ algorithm: 'triple-gail', preset: 'web', seed: 1, ... }, demoSet)`: the config is
/// the CLI's (camelCase); fields other than `preset` override the preset's values.
/// `new Trainer({ task: 'rts', ... }, DemoSet.minirts({ train: 40 }))`: the Mini-RTS task.
#[wasm_bindgen]
pub struct Trainer {
    /// Shared with a `train()` run in flight, which holds it borrowed while it runs.
    inner: Rc<RefCell<AnyTrainer>>,
    /// Iterations done, readable while a run holds the trainer.
    iteration: Rc<Cell<usize>>,
    /// Facts of the trainer that never change, readable while a run holds it.
    compute: Compute,
    kind: TaskKind,
    state_size: usize,
}

/// What a method called while `train()` runs throws.
fn busy() -> JsError {
    JsError::new(
        "the trainer is training: wait for the promise train() returned (or return false from \
         its callback to stop it)",
    )
}

/// A promise of the event loop's next task (a 0 ms timer): the pause between two iterations
/// of `train()`, in which a Worker's messages are delivered.
fn next_task() -> impl Future<Output = ()> {
    let p = js_sys::Promise::new(&mut |resolve, _| {
        let global = js_sys::global();
        let timer = js_sys::Reflect::get(&global, &JsValue::from_str("setTimeout"))
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        let scheduled = timer.is_some_and(|f| f.call2(&global, &resolve, &0.into()).is_ok());
        if !scheduled {
            let _ = resolve.call0(&JsValue::NULL);
        }
    });
    async move {
        let _ = wasm_bindgen_futures::JsFuture::from(p).await;
    }
}

/// The value of `key` taken out of `obj`, one of `T`'s names, if given.
fn take_choice<T: Choice>(
    obj: &mut serde_json::Map<String, serde_json::Value>,
    key: &str,
) -> Result<Option<T>, Error> {
    match obj.remove(key) {
        None => Ok(None),
        Some(serde_json::Value::String(s)) => choice::parse(&s, key).map(Some),
        Some(v) => Err(Error::config(
            key,
            format!(
                "must be one of {}, got {v}",
                choice::names::<T>().join(", ")
            ),
        )),
    }
}

/// Split `config` into the task it asks for (`task`, if given), where the networks run
/// (`compute`, cpu by default) and the training config.
/// A config's parts: the task, where it computes, the Mini-RTS input and the training config.
type ConfigParts = (Option<TaskKind>, Compute, TaskOptions, TrainConfig);

fn split_config(config: JsValue) -> Result<ConfigParts, JsError> {
    let mut v = object_from_js(config, "training config")?;
    let obj = v.as_object_mut().expect("an object");
    let compute = take_choice(obj, "compute")?.unwrap_or_default();
    let task = take_choice(obj, "task")?;
    let rts = match obj.remove("rtsInput") {
        Some(r) => serde_json::from_value(r).map_err(|e| {
            Error::config(
                "rtsInput",
                format!("must be {{ head?: 'flags' | 'categorical', memory?: boolean }}: {e}"),
            )
        })?,
        None => RtsInput::default(),
    };
    let mut flag = |key: &str| match obj.remove(key) {
        None | Some(serde_json::Value::Null) => Ok(false),
        Some(serde_json::Value::Bool(b)) => Ok(b),
        Some(other) => Err(Error::config(
            key,
            format!("must be true or false, got {other}"),
        )),
    };
    let onset = flag("onset")?;
    let primitive = flag("primitive")?;
    let options = TaskOptions {
        rts,
        onset,
        primitive,
    };
    Ok((task, compute, options, TrainConfig::from_json(v)?))
}

#[wasm_bindgen]
impl Trainer {
    /// The full config a `new Trainer(config, demos)` would train with (the overrides over
    /// their preset), or the core's error for an invalid one: a form can be checked with it
    /// before any demonstrations are built.
    #[wasm_bindgen(js_name = checkConfig, unchecked_return_type = "TrainConfig")]
    pub fn check_config(
        #[wasm_bindgen(
            unchecked_param_type = "(Overrides<TrainConfig> & { task?: TaskKind, compute?: Compute, rtsInput?: Partial<RtsInput>, onset?: boolean, primitive?: boolean }) | undefined"
        )]
        config: JsValue,
    ) -> Result<JsValue, JsError> {
        let (_, compute, _, config) = split_config(config)?;
        compute.device()?;
        to_js(&config)
    }

    /// A fresh trainer for `demos` (networks initialised from the config's seed).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(
            unchecked_param_type = "(Overrides<TrainConfig> & { task?: TaskKind, compute?: Compute, rtsInput?: Partial<RtsInput>, onset?: boolean, primitive?: boolean }) | undefined"
        )]
        config: JsValue,
        demos: &DemoSet,
    ) -> Result<Trainer, JsError> {
        let (task, compute, options, config) = split_config(config)?;
        let kind = demos.core().kind();
        if let Some(t) = task.filter(|&t| t != kind) {
            let hint = match kind {
                TaskKind::Rts => "pass { task: 'rts' } or driving demonstrations",
                TaskKind::Driving => "Mini-RTS demonstrations come from DemoSet.minirts()",
            };
            return Err(Error::config(
                "task",
                format!(
                    "is '{}' but the demonstrations are for '{}' ({hint})",
                    t.name(),
                    kind.name()
                ),
            )
            .into());
        }
        Ok(Trainer::wrap(AnyTrainer::new(
            demos.core(),
            config,
            compute,
            options,
        )?))
    }

    /// Where the networks run: `'cpu'` or `'gpu'`.
    #[wasm_bindgen(getter, unchecked_return_type = "Compute")]
    pub fn compute(&self) -> String {
        self.compute.name().into()
    }

    /// The task: `'driving'` or `'rts'`.
    #[wasm_bindgen(getter, unchecked_return_type = "TaskKind")]
    pub fn task(&self) -> String {
        self.kind.name().into()
    }

    /// Run one iteration; returns its metrics.
    #[wasm_bindgen(unchecked_return_type = "IterationMetrics")]
    pub fn iterate(&mut self) -> Result<JsValue, JsError> {
        let mut t = self.inner_mut()?;
        let m = t.iterate()?;
        self.iteration.set(t.iteration());
        to_js(&m)
    }

    /// Train until `until` iterations are done in all (the core's training loop, which the CLI
    /// and the experiments run too), calling `onIteration(metrics)` after each; returning
    /// `false` from it stops the run there. Between iterations the run waits for the event
    /// loop's next task (a 0 ms timer), so that a Worker receives its messages (a stop) while it
    /// trains; meanwhile `iteration`, `compute`, `task` and `stateSize` read as usual and the
    /// other methods throw. Resolves to `{ iterations, iteration, stopped }` (iterations this
    /// run did, done in all, whether the callback stopped it early); rejects with an
    /// iteration's error or what the callback threw.
    #[wasm_bindgen(unchecked_return_type = "Promise<Trained>")]
    pub fn train(
        &self,
        until: usize,
        #[wasm_bindgen(
            js_name = onIteration,
            unchecked_param_type = "(metrics: IterationMetrics) => boolean | void"
        )]
        on_iteration: js_sys::Function,
    ) -> js_sys::Promise {
        let (inner, count) = (self.inner.clone(), self.iteration.clone());
        // The run holds the trainer borrowed across its pauses on purpose: that is what makes
        // every other method throw `busy` until it ends (one thread; nothing else awaits it).
        #[allow(clippy::await_holding_refcell_ref)]
        wasm_bindgen_futures::future_to_promise(async move {
            let mut t = inner.try_borrow_mut().map_err(|_| busy())?;
            let mut thrown: Option<JsValue> = None;
            let mut after_each = |_: &AnyTrainer, step: &Step<'_>| {
                count.set(step.iteration);
                let go = to_js(step.metrics)
                    .map_err(JsValue::from)
                    .and_then(|m| on_iteration.call1(&JsValue::NULL, &m));
                Ok(match go {
                    Ok(v) if v == JsValue::FALSE => ControlFlow::Break(()),
                    Ok(_) => ControlFlow::Continue(()),
                    Err(e) => {
                        thrown = Some(e);
                        ControlFlow::Break(())
                    }
                })
            };
            let run = training::train_pausing(&mut *t, until, &mut after_each, next_task).await;
            count.set(t.iteration());
            if let Some(e) = thrown {
                return Err(e);
            }
            Ok(to_js(&run.map_err(JsError::from)?)?)
        })
    }

    /// The evaluation a short run ends with, and the split it read (`{ split, report, experts }`):
    /// on Mini-RTS 50 validation games against each built-in AI (and the matched experts' win
    /// rates on them); on `i80-intent` 60 test episodes with the executed skills against the
    /// experts' (`modes`) and the commanded runs; on other driving sets the test split, or the
    /// training split of a set without test demonstrations (a recorded drive).
    #[wasm_bindgen(js_name = evaluateRunEnd, unchecked_return_type = "RunEnd")]
    pub fn evaluate_run_end(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner()?.evaluate_run_end()?)
    }

    /// The RTS task's measure of the current model: its win rates against both built-in AIs
    /// over fresh games of the split's match seed (`{ split: 'test', episodes: 100, demoLabels:
    /// false }` by default; `episodes` is games per AI).
    #[wasm_bindgen(js_name = evaluateRts, unchecked_return_type = "RtsEvaluation")]
    pub fn evaluate_rts(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "EvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        match self.evaluate_any(options)? {
            AnyReport::Rts(r) => to_js(&r),
            _ => Err(JsError::new(
                "evaluateRts is for the RTS task; a driving trainer has evaluate()",
            )),
        }
    }

    /// The paper's metrics of the current model, on the test split by default (driving; an RTS
    /// trainer has `evaluateRts`).
    #[wasm_bindgen(unchecked_return_type = "EvalReport")]
    pub fn evaluate(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "EvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        match self.evaluate_any(options)? {
            AnyReport::Driving(r) => to_js(&r),
            _ => Err(JsError::new(
                "evaluate is for the driving task; an RTS trainer has evaluateRts()",
            )),
        }
    }

    /// The current model, frozen for deployment: `agent.act(state, prevAction, label)` asks it
    /// for one decision, `agent.step(simulator)` drives with it. (A copy of the networks: take it
    /// once, not at every step.)
    pub fn agent(&self) -> Result<Agent, JsError> {
        Ok(Agent::from_core(self.inner()?.agent()))
    }

    /// A state for `act` from a `Simulator.observation()` and the ego's lateral positions y (m)
    /// since the episode's start (the last one current): the observation followed by the
    /// lateral displacements over the last 5, 10, 20, 40, 80 and 130 steps, / 3.7 m; with
    /// `stateSize` (a model's `stateSize`) that many values: 50 on `i80-intent`, whose states
    /// stop at the 40-step lag and end with the route features, which need `frontX`, the ego's
    /// front position along the road (m).
    pub fn state(
        observation: &[f32],
        lateral_positions: &[f32],
        state_size: Option<usize>,
        front_x: Option<f64>,
    ) -> Result<Float32Array, JsError> {
        let n = state_size.unwrap_or(crate::task::highway_state::HIGHWAY_STATE_SIZE);
        Ok(Float32Array::from(
            &state_from(observation, lateral_positions, front_x, n)?[..],
        ))
    }

    /// Length of a state.
    #[wasm_bindgen(getter, js_name = stateSize)]
    pub fn state_size(&self) -> usize {
        self.state_size
    }

    /// Iterations done.
    #[wasm_bindgen(getter)]
    pub fn iteration(&self) -> usize {
        self.iteration.get()
    }

    /// The full configuration (preset values filled in).
    #[wasm_bindgen(getter, unchecked_return_type = "Complete<TrainConfig>")]
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.inner()?.config())
    }

    /// The reference lines of the live charts, measured on the validation data: for
    /// `selectionAccuracy`, chance, the most frequent label and the rule-based label readers
    /// (driving: the displacement rule; Mini-RTS: always anti-SIMPLE, the sighting rule, the
    /// fogged ceiling). `[{ metric, value, label }]`.
    #[wasm_bindgen(unchecked_return_type = "Reference[]")]
    pub fn references(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner()?.references()?)
    }

    /// The model file as bytes (config, normaliser, networks, optimiser states, checksum).
    pub fn save(&self) -> Result<Vec<u8>, JsError> {
        Ok(self.inner()?.save()?)
    }

    /// A trainer restored from `save()` bytes for the same demonstrations, its networks on
    /// `compute` (`'cpu'` by default); truncated or corrupted bytes throw.
    pub fn load(
        bytes: &[u8],
        demos: &DemoSet,
        #[wasm_bindgen(unchecked_optional_param_type = "Compute")] compute: Option<String>,
    ) -> Result<Trainer, JsError> {
        let compute: Compute = compute.as_deref().unwrap_or("cpu").parse()?;
        Ok(Trainer::wrap(AnyTrainer::load(
            demos.core(),
            bytes,
            compute,
        )?))
    }
}

impl Trainer {
    fn wrap(inner: AnyTrainer) -> Trainer {
        Trainer {
            iteration: Rc::new(Cell::new(inner.iteration())),
            compute: inner.compute(),
            kind: inner.kind(),
            state_size: inner.state_size(),
            inner: Rc::new(RefCell::new(inner)),
        }
    }

    /// The trainer, unless a `train()` run holds it.
    fn inner(&self) -> Result<Ref<'_, AnyTrainer>, JsError> {
        self.inner.try_borrow().map_err(|_| busy())
    }

    fn inner_mut(&self) -> Result<RefMut<'_, AnyTrainer>, JsError> {
        self.inner.try_borrow_mut().map_err(|_| busy())
    }

    fn evaluate_any(&self, options: JsValue) -> Result<AnyReport, JsError> {
        let o: EvalOptions = from_js(options, "evaluate options")?;
        Ok(self.inner()?.evaluate(&o)?)
    }
}
