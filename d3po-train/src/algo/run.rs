//! A training run from its first update to its last: when to evaluate,
//! which evaluation is the best, and in which order a run's results are
//! committed. Where the results go ([`RunOutput`]: the CLI's run directory)
//! and how a policy is evaluated ([`Evaluator`]) are the caller's, so the
//! tests can script HVs and record every write.
//!
//! * **Schedule.** With `eval_every = E > 0` the untrained policy is
//!   evaluated before the first update ([`RunOutput::initial`]), and an
//!   update is evaluated once its step count reaches the next evaluation
//!   point: E, 2E, … in turn (each update, when a batch is more than E
//!   steps), and after a resume the first multiple of E above the
//!   checkpoint's steps. The last update is always evaluated: the final
//!   report.
//! * **Best.** An evaluation becomes the best when its HV is strictly
//!   greater than the best's, so a tie keeps the earlier model. A NaN or
//!   infinite HV (an overflowed evaluation) is logged, never the best.
//! * **Commit order.** An evaluated update writes its log line, then
//!   `best.d3po` if it is the new best, then the checkpoint, which commits
//!   both; a kill in between is undone by the next resume (`cli::run_dir`).
//!   An update that is not evaluated is logged and becomes the state saved
//!   when the run stops. A new run saves its starting state at once, so a
//!   run killed before its first evaluation can be resumed.
//! * **Stopping.** A failed update or evaluation saves the last committed
//!   state and ends the run with the error ([`RunOutput::stopped`] says how
//!   to continue). A stop request (Ctrl-C) is honoured between updates and
//!   inside an evaluation (which may take minutes): the state after the
//!   last update that needed no evaluation or whose evaluation was done is
//!   saved; an update whose evaluation was cut short is redone on resume.

use super::checkpoint::{BEST_METRIC, BestEval, Checkpoint};
use super::trainer::{LogLine, Trainer};
use crate::eval::policy_eval::{EvalReport, EvaluationStopped, Protocol};

/// One evaluation: the numbers the run needs and the evaluator's report.
#[derive(Clone, Debug)]
pub struct Evaluation<R> {
    /// Hypervolume of the front: decides the best.
    pub hv: f64,
    /// Expected utility (logged).
    pub eu: f64,
    pub report: R,
}

/// Evaluates a trainer's current policy.
pub trait Evaluator {
    type Report;
    /// Evaluates `trainer`'s policy under `protocol` (the run's preferences
    /// and episodes are in `trainer.cfg`). Gives up with
    /// [`EvaluationStopped`] once `stop()` is true.
    fn evaluate(
        &mut self,
        trainer: &Trainer,
        protocol: &Protocol,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> anyhow::Result<Evaluation<Self::Report>>;
}

/// The real evaluation: the exported model, run by d3po-infer
/// ([`Trainer::evaluate_until`]).
pub struct PolicyEvaluator;

impl Evaluator for PolicyEvaluator {
    type Report = EvalReport;

    fn evaluate(
        &mut self,
        trainer: &Trainer,
        protocol: &Protocol,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> anyhow::Result<Evaluation<EvalReport>> {
        let (prefs, episodes) = (trainer.cfg.eval_prefs, trainer.cfg.eval_episodes);
        let report = trainer.evaluate_until(protocol, prefs, episodes, stop)?;
        Ok(Evaluation {
            hv: report.metrics.hv.value,
            eu: report.metrics.eu,
            report,
        })
    }
}

/// Where a run's results go, in the order [`RunLoop`] decides.
pub trait RunOutput<R> {
    /// The untrained policy's evaluation and model.
    fn initial(&mut self, eval: &Evaluation<R>, model: &[u8]) -> anyhow::Result<()>;
    /// One update's log line.
    fn append_log(&mut self, line: &LogLine) -> anyhow::Result<()>;
    /// The model of a new best evaluation (`best.d3po`).
    fn write_best(&mut self, model: &[u8]) -> anyhow::Result<()>;
    /// The commit point (`checkpoint.json`).
    fn save_checkpoint(&mut self, checkpoint: &Checkpoint) -> anyhow::Result<()>;
    /// The error a failed update or evaluation ends the run with: `error`,
    /// where the run stopped (`steps`) and how to continue from
    /// `last_good`, whose saving gave `saved`.
    fn stopped(
        &mut self,
        error: anyhow::Error,
        steps: u64,
        last_good: &Checkpoint,
        saved: anyhow::Result<()>,
    ) -> anyhow::Error;
    /// Called after every update (progress lines).
    fn progress(&mut self, _line: &LogLine, _trainer: &Trainer) {}
}

/// How a run ended, when it did not fail.
#[derive(Debug)]
pub enum End<R> {
    /// Every step done; the final evaluation, or `None` for a resumed run
    /// that had nothing left to do (its last update was evaluated before).
    Finished(Option<Evaluation<R>>),
    /// A stop was requested; the state after `updates` updates (`steps`
    /// steps) is saved. `abandoned`: the update whose evaluation was cut
    /// short (not committed).
    Interrupted {
        updates: u64,
        steps: u64,
        abandoned: Option<u64>,
    },
}

/// Whether an evaluation's `hv` replaces `best`: strictly greater, and
/// finite (a NaN would stay the best for good, as nothing compares greater,
/// and JSON stores NaN and ±∞ as `null`, which no resume reads).
pub fn is_better(hv: f64, best: Option<&BestEval>) -> bool {
    hv.is_finite() && best.is_none_or(|b| hv > b.value)
}

/// A run in progress: the trainer, its schedule and its last committed state.
pub struct RunLoop<E, O> {
    trainer: Trainer,
    total_steps: u64,
    protocol: Protocol,
    env_options: Vec<String>,
    evaluator: E,
    output: O,
    next_eval: u64,
    last_good: Checkpoint,
}

impl<E: Evaluator, O: RunOutput<E::Report>> RunLoop<E, O> {
    /// A run of `trainer` (new, or resumed from a checkpoint) up to
    /// `total_steps`, evaluated under `protocol`; `env_options` are the
    /// option strings its checkpoints record.
    pub fn new(
        trainer: Trainer,
        total_steps: u64,
        protocol: Protocol,
        env_options: Vec<String>,
        evaluator: E,
        output: O,
    ) -> Self {
        let every = trainer.cfg.eval_every;
        let next_eval = (trainer.steps / every.max(1) + 1) * every;
        let last_good = trainer.checkpoint(&env_options);
        RunLoop {
            trainer,
            total_steps,
            protocol,
            env_options,
            evaluator,
            output,
            next_eval,
            last_good,
        }
    }

    pub fn trainer(&self) -> &Trainer {
        &self.trainer
    }

    /// Runs to the end or to a stop request (`stop()` is polled between
    /// updates and during evaluations). `fresh`: a new run, whose starting
    /// state is saved first.
    pub fn run(
        &mut self,
        fresh: bool,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> anyhow::Result<End<E::Report>> {
        if fresh {
            self.output.save_checkpoint(&self.last_good)?;
        }
        let every = self.trainer.cfg.eval_every;
        if every > 0 && self.trainer.updates == 0 {
            // The untrained policy, the baseline the run should beat.
            let eval = match self.evaluate(stop) {
                Ok(eval) => eval,
                Err(Fault::Stopped) => return self.interrupted(None),
                Err(Fault::Failed(e)) => {
                    return Err(self.stopped(e.context("evaluating the untrained policy"), 0));
                }
            };
            // Its model too, so it can be evaluated under any protocol later.
            let model = self.trainer.export()?;
            self.output.initial(&eval, &model)?;
        }
        let mut final_eval = None;
        while self.trainer.steps < self.total_steps {
            if stop() {
                // Every update so far is logged: commit the last one and stop.
                return self.interrupted(None);
            }
            let mut line = match self.trainer.iterate() {
                Ok(line) => line,
                Err(e) => return Err(self.stopped(e, self.trainer.steps)),
            };
            let last = self.trainer.steps >= self.total_steps;
            if last || (every > 0 && self.trainer.steps >= self.next_eval) {
                if !last {
                    self.next_eval += every;
                }
                // An evaluation that fails or is cut short leaves this update
                // uncommitted: the resumed run redoes it (deterministically)
                // and evaluates again.
                let eval = match self.evaluate(stop) {
                    Ok(eval) => eval,
                    Err(Fault::Stopped) => return self.interrupted(Some(self.trainer.updates)),
                    Err(Fault::Failed(e)) => {
                        let e =
                            e.context(format!("evaluating after update {}", self.trainer.updates));
                        return Err(self.stopped(e, self.trainer.steps));
                    }
                };
                line.eval_hv = Some(eval.hv);
                line.eval_eu = Some(eval.eu);
                // Log line, then best.d3po, then the checkpoint that commits both.
                self.output.append_log(&line)?;
                if is_better(eval.hv, self.trainer.best.as_ref()) {
                    let model = self.trainer.export()?;
                    self.output.write_best(&model)?;
                    self.trainer.best = Some(BestEval {
                        metric: BEST_METRIC.into(),
                        protocol: self.protocol.clone(),
                        prefs: self.trainer.cfg.eval_prefs,
                        episodes: self.trainer.cfg.eval_episodes,
                        value: eval.hv,
                        update: self.trainer.updates,
                        steps: self.trainer.steps,
                        model,
                    });
                }
                self.last_good = self.trainer.checkpoint(&self.env_options);
                self.output.save_checkpoint(&self.last_good)?;
                if last {
                    final_eval = Some(eval);
                }
            } else {
                self.output.append_log(&line)?;
                self.last_good = self.trainer.checkpoint(&self.env_options);
            }
            self.output.progress(&line, &self.trainer);
        }
        Ok(End::Finished(final_eval))
    }

    /// One evaluation of the current policy (outside the schedule too: the
    /// final report of a resumed run that had nothing left to do).
    pub fn evaluate_now(
        &mut self,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> anyhow::Result<Evaluation<E::Report>> {
        self.evaluator.evaluate(&self.trainer, &self.protocol, stop)
    }

    fn evaluate(
        &mut self,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Evaluation<E::Report>, Fault> {
        self.evaluate_now(stop).map_err(|e| {
            if e.is::<EvaluationStopped>() {
                Fault::Stopped
            } else {
                Fault::Failed(e)
            }
        })
    }

    fn interrupted(&mut self, abandoned: Option<u64>) -> anyhow::Result<End<E::Report>> {
        self.output.save_checkpoint(&self.last_good)?;
        Ok(End::Interrupted {
            updates: self.last_good.updates,
            steps: self.last_good.steps,
            abandoned,
        })
    }

    fn stopped(&mut self, error: anyhow::Error, steps: u64) -> anyhow::Error {
        let saved = self.output.save_checkpoint(&self.last_good);
        self.output.stopped(error, steps, &self.last_good, saved)
    }
}

/// Why an evaluation gave no result.
enum Fault {
    Stopped,
    Failed(anyhow::Error),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::trainer::RunSpec;
    use crate::algo::{Config, Preset};
    use crate::env::EnvOptions;

    const ENV: &str = "deep-sea-treasure-v0";
    /// Steps per update of [`trainer`].
    const BATCH: u64 = 16;

    /// A tiny deep-sea-treasure trainer: 2 envs × 8 steps, a 4-wide network.
    fn trainer(eval_every: u64) -> Trainer {
        let cfg = Config {
            num_envs: 2,
            rollout_steps: 8,
            minibatches: 1,
            epochs: 1,
            hidden: vec![4],
            eval_every,
            eval_prefs: 2,
            ..Config::for_env(Preset::Paper, ENV)
        };
        let run = RunSpec {
            env_id: ENV.into(),
            env_options: EnvOptions::new(),
            total_steps: 0,
            seed: 3,
        };
        Trainer::new(cfg, run).unwrap()
    }

    /// Gives the scripted HVs in order, one per evaluation, and records
    /// after which update each was asked for.
    struct Scripted {
        hvs: Vec<f64>,
        asked_at: Vec<u64>,
        /// Sets the flag when asked after this update: a Ctrl-C arriving
        /// during that evaluation.
        stop_when_asked_at: Option<(u64, std::sync::Arc<std::sync::atomic::AtomicBool>)>,
    }

    impl Scripted {
        fn new(hvs: &[f64]) -> Self {
            Scripted {
                hvs: hvs.to_vec(),
                asked_at: Vec::new(),
                stop_when_asked_at: None,
            }
        }
    }

    impl Evaluator for Scripted {
        type Report = ();

        fn evaluate(
            &mut self,
            t: &Trainer,
            _: &Protocol,
            stop: &(dyn Fn() -> bool + Sync),
        ) -> anyhow::Result<Evaluation<()>> {
            if let Some((at, flag)) = &self.stop_when_asked_at
                && t.updates == *at
            {
                flag.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            if stop() {
                return Err(EvaluationStopped.into());
            }
            let k = self.asked_at.len();
            let hv = *self
                .hvs
                .get(k)
                .ok_or_else(|| anyhow::anyhow!("HV {k} not scripted"))?;
            self.asked_at.push(t.updates);
            Ok(Evaluation {
                hv,
                eu: 0.0,
                report: (),
            })
        }
    }

    /// Every write, in order, and the last checkpoint as the JSON a resume reads.
    #[derive(Default)]
    struct Recorder {
        events: Vec<String>,
        checkpoint: Vec<u8>,
    }

    impl RunOutput<()> for Recorder {
        fn initial(&mut self, _: &Evaluation<()>, _: &[u8]) -> anyhow::Result<()> {
            self.events.push("initial".into());
            Ok(())
        }
        fn append_log(&mut self, line: &LogLine) -> anyhow::Result<()> {
            self.events.push(format!("log {}", line.update));
            Ok(())
        }
        fn write_best(&mut self, _: &[u8]) -> anyhow::Result<()> {
            self.events.push("best".into());
            Ok(())
        }
        fn save_checkpoint(&mut self, c: &Checkpoint) -> anyhow::Result<()> {
            self.events.push(format!("checkpoint {}", c.updates));
            self.checkpoint = serde_json::to_vec(c)?;
            Ok(())
        }
        fn stopped(
            &mut self,
            e: anyhow::Error,
            _: u64,
            _: &Checkpoint,
            _: anyhow::Result<()>,
        ) -> anyhow::Error {
            e
        }
    }

    fn run(
        t: Trainer,
        updates: u64,
        fresh: bool,
        hvs: &[f64],
    ) -> (RunLoop<Scripted, Recorder>, End<()>) {
        let mut r = RunLoop::new(
            t,
            updates * BATCH,
            Protocol::paper(1),
            Vec::new(),
            Scripted::new(hvs),
            Recorder::default(),
        );
        let end = r.run(fresh, &|| false).unwrap();
        (r, end)
    }

    fn resumed(checkpoint: &[u8]) -> Trainer {
        Trainer::resume(Checkpoint::from_json(checkpoint).unwrap()).unwrap()
    }

    /// An evaluation every update: log, best (when strictly better), then
    /// the checkpoint; a tie keeps the earlier model.
    #[test]
    fn a_tie_keeps_the_earlier_best_and_every_evaluation_commits_in_order() {
        let (r, end) = run(trainer(BATCH), 4, true, &[5.0, 3.0, 7.0, 7.0, 6.0]);
        assert!(matches!(end, End::Finished(Some(ref e)) if e.hv == 6.0));
        let expected = [
            "checkpoint 0",
            "initial",
            "log 1",
            "best",
            "checkpoint 1",
            "log 2",
            "best",
            "checkpoint 2",
            "log 3",
            "checkpoint 3",
            "log 4",
            "checkpoint 4",
        ];
        assert_eq!(r.output.events, expected);
        let best = r.trainer().best.as_ref().unwrap();
        assert_eq!((best.value, best.update, best.steps), (7.0, 2, 2 * BATCH));
        // The untrained policy is the baseline, not a candidate for the best.
        assert_eq!(r.evaluator.asked_at, [0, 1, 2, 3, 4]);
    }

    /// `eval_every` = 2.5 updates: updates 3 and 5 (the first at or past 40
    /// and 80 steps) and the last; a run resumed after update 3 keeps that
    /// schedule.
    #[test]
    fn the_schedule_survives_a_resume() {
        let (whole, _) = run(trainer(40), 6, true, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(whole.evaluator.asked_at, [0, 3, 5, 6]);
        let (first, _) = run(trainer(40), 3, true, &[1.0, 2.0]);
        let (again, _) = run(resumed(&first.output.checkpoint), 6, false, &[3.0, 4.0]);
        assert_eq!(again.evaluator.asked_at, [5, 6]);
        assert_eq!(
            again.output.events[0], "log 4",
            "a resumed run saves nothing first"
        );
    }

    /// Resumed from the checkpoint's JSON text, an evaluation tying the
    /// best is not better: the best read back is the very value written
    /// (issue 27: these HVs came back one ULP low and the tie replaced it).
    #[test]
    fn a_resumed_run_sees_a_tie_with_the_best_as_a_tie() {
        for hv in [3150909.0353456642, 224.76147244168354, 0.1 + 0.2] {
            let (first, _) = run(trainer(BATCH), 2, true, &[1.0, hv, hv - 1.0]);
            let best = first.trainer().best.clone().unwrap();
            assert_eq!((best.value.to_bits(), best.update), (hv.to_bits(), 1));
            let t = resumed(&first.output.checkpoint);
            assert_eq!(t.best.as_ref().unwrap().value.to_bits(), hv.to_bits());
            let (again, _) = run(t, 4, false, &[hv, hv]);
            assert!(
                !again.output.events.iter().any(|e| e == "best"),
                "{hv}: a tie replaced the best: {:?}",
                again.output.events
            );
            let saved = Checkpoint::from_json(&again.output.checkpoint).unwrap();
            let b = saved.best.unwrap();
            assert_eq!((b.value.to_bits(), b.update), (hv.to_bits(), 1));
        }
    }

    /// A NaN or infinite HV (an overflowed evaluation) is logged but never
    /// the best: it cannot be compared, and JSON would store it as `null`,
    /// which no resume reads. The first finite HV after it is the best.
    #[test]
    fn a_non_finite_hv_never_becomes_the_best() {
        let hvs = [0.0, f64::NAN, f64::INFINITY, 2.0, f64::NAN, 1.0];
        let (r, _) = run(trainer(BATCH), 5, true, &hvs);
        let best = r.trainer().best.as_ref().unwrap();
        assert_eq!((best.value, best.update), (2.0, 3));
        let bests = r.output.events.iter().filter(|e| *e == "best").count();
        assert_eq!(bests, 1, "{:?}", r.output.events);
        let t = resumed(&r.output.checkpoint);
        assert_eq!(t.best.map(|b| b.value), Some(2.0));
        // Only non-finite HVs: no best at all, and the checkpoint still reads.
        let (r, _) = run(
            trainer(BATCH),
            2,
            true,
            &[f64::NAN, f64::NAN, f64::NEG_INFINITY],
        );
        assert!(r.trainer().best.is_none());
        assert!(!r.output.events.iter().any(|e| e == "best"));
        resumed(&r.output.checkpoint);
    }

    /// A stop asked for during an evaluation: the evaluated update is not
    /// committed (the checkpoint holds the update before), and the run
    /// resumed from there redoes it and evaluates it.
    #[test]
    fn a_stop_during_an_evaluation_commits_the_update_before() {
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let mut evaluator = Scripted::new(&[1.0, 2.0]);
        evaluator.stop_when_asked_at = Some((4, flag.clone()));
        let mut r = RunLoop::new(
            trainer(2 * BATCH),
            6 * BATCH,
            Protocol::paper(1),
            Vec::new(),
            evaluator,
            Recorder::default(),
        );
        let end = r
            .run(true, &|| flag.load(std::sync::atomic::Ordering::Relaxed))
            .unwrap();
        assert!(
            matches!(
                end,
                End::Interrupted {
                    updates: 3,
                    steps: 48,
                    abandoned: Some(4)
                }
            ),
            "{end:?}"
        );
        let expected = [
            "checkpoint 0",
            "initial",
            "log 1",
            "log 2",
            "best",
            "checkpoint 2",
            "log 3",
            "checkpoint 3",
        ];
        assert_eq!(r.output.events, expected);
        let (again, _) = run(resumed(&r.output.checkpoint), 6, false, &[3.0, 4.0]);
        assert_eq!(again.evaluator.asked_at, [4, 6]);
        assert_eq!(again.output.events[..3], ["log 4", "best", "checkpoint 4"]);
    }
}
