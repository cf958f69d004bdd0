//! What a session prints, as text and JSON: `train --trace`'s rows,
//! `train`'s description, table, legend and summary, and a rules file's
//! rules as a person reads them. No I/O: the callers write it.

use super::outcome::TrainOutcome;
use super::robot::{Robot, XcsPopulation};
use crate::numeric::Numeric;
use crate::output::JSON_SCHEMA;
use crate::report::rules_file::Header;
use crate::report::rules_text;
use crate::train::baseline::Baselines;
use crate::train::robot::{
    evaluation_seed, total_arith, Driver, Observation, PerNode, PhaseReport, TrainConfig,
    TrainMode, XcsNodes,
};
use crate::train::stuck::{STUCK_CELLS, STUCK_CYCLES};
use crate::train::task::TaskFigures;
use lcs_nostd::robot::{wiring, Inputs, Node, NodeMap, PassThrough, Percept, Wiring, MOVE_BITS};
use lcs_nostd::Strength;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// The header line of `train --trace`: one row per cycle.
///
/// - `step`: cycles so far, this one included;
/// - `phase`: the training phase;
/// - `percept`: the 16 detector bits (object bearing, lair bearing, obstacle
///   ring, emergency, lost; see `lcs_nostd::robot::Percept`);
/// - `controller_move`: the move the controller's effectors output, the one
///   judged, as its 4-bit effector message (direction, most significant bit
///   first, then 1 for two steps);
/// - `executed_move`: the move the world executed (the trainer's while it drives);
/// - `teacher_drives`: 1 when the trainer moved the robot;
/// - `correct`: 1 when `controller_move` is a correct move; its mean over
///   the file is the summary's `cumulative_correct_ratio`;
/// - `posted_<system>`: the move message each system posted (`AVOID`'s in
///   world directions), empty when the controller has no such system;
/// - `correct_<system>`: 1 when it was right by its own signal, empty when none;
/// - `list_<system>`: the message list the system matched this cycle, its
///   entries as bits separated by spaces (each a verbatim slice of the
///   detector message or a post of another system, tagged with its poster
///   where a list holds several; see docs/architecture.md), empty when the
///   controller has no such system (the monolithic one reads the percept).
pub fn trace_header() -> String {
    let mut header =
        String::from("step,phase,percept,controller_move,executed_move,teacher_drives,correct");
    for prefix in ["posted", "correct", "list"] {
        for node in Node::ALL {
            let _ = write!(header, ",{prefix}_{}", node.name().to_lowercase());
        }
    }
    header
}

/// What a trace row needs to rebuild the lists: the hierarchy's inputs
/// and wiring (`None` for the monolithic controller, which has no lists).
pub type TraceLists = Option<(Inputs, Wiring)>;

/// The [`TraceLists`] of a training run.
pub fn trace_lists(config: &TrainConfig) -> TraceLists {
    (config.mode != TrainMode::Monolithic).then_some((config.inputs, config.wiring))
}

/// One row of `train --trace` (see [`trace_header`]).
pub fn trace_row(seen: &Observation, lists: TraceLists) -> String {
    let mut row = format!(
        "{},{},{BITS}{},{BITS}{},{BITS}{},{},{}",
        seen.step,
        seen.phase.name,
        seen.percept.to_message(),
        seen.trace.action.to_message(),
        seen.executed.to_message(),
        (seen.phase.driver == Driver::Teacher) as u8,
        seen.judgement.whole as u8
    );
    for posted in seen.trace.posted.values() {
        row.push(',');
        if let Some(m) = posted {
            let _ = write!(row, "{BITS}{}", m.to_message());
        }
    }
    for own in seen.judgement.own.values() {
        row.push(',');
        if let Some(correct) = own {
            let _ = write!(row, "{}", *correct as u8);
        }
    }
    for node in Node::ALL {
        row.push(',');
        if let Some((inputs, wiring)) = lists {
            // The posts the hierarchy built each list from: every system
            // posts once a cycle, so the trace's posts are those it read.
            let (list, _) = wiring::list(node, seen.percept, inputs, wiring, &seen.trace.posted);
            for (k, message) in list.iter().enumerate() {
                let _ = write!(row, "{}{BITS}{message}", if k == 0 { "" } else { " " });
            }
        }
    }
    row
}

/// The bytes the `list_<system>` columns of a row take: each entry's
/// [`BITS`] mark, its bits and a separator (the widths are fixed by the
/// inputs and the wiring).
fn list_bytes(lists: TraceLists) -> u64 {
    let Some((inputs, wiring)) = lists else {
        return 0;
    };
    let percept = Percept {
        object: lcs_nostd::robot::Direction::N,
        lair: lcs_nostd::robot::Direction::N,
        obstacles: 0,
        emergency: false,
        lost: false,
    };
    Node::ALL
        .into_iter()
        .map(|node| {
            let (list, _) = wiring::list(node, &percept, inputs, wiring, &NodeMap::splat(None));
            list.iter().map(|m| u64::from(m.len()) + 2).sum::<u64>()
        })
        .sum()
}

/// The most bytes a row of `train --trace` takes besides its step number:
/// a phase name of at most 9 characters (`operation`; `monolithic`, one
/// more, posts no moves), 24 percept and move bits, 2 flags, 5 posted
/// moves of 4 bits, each of the 8 bit strings marked ([`BITS`]), 5 flags,
/// 16 commas and the line end (the lists aside: [`list_bytes`]).
const TRACE_ROW_BYTES: u64 = 9 + 24 + 2 + 20 + 8 + 5 + 16 + 1;

/// What marks every bit string of a trace row (`b0110`): a CSV reader that
/// guesses types (pandas' `read_csv`) then keeps it as text, its leading
/// zeros included, instead of reading `0110` as the number 110.
pub const BITS: &str = "b";

/// The bytes `train --trace` writes for `steps` cycles, at most: every row
/// counted with the longest step number, with the lists of `lists`.
pub fn trace_bytes(steps: u64, lists: TraceLists) -> u64 {
    let step_digits = u64::from(steps.max(1).ilog10()) + 1;
    steps * (TRACE_ROW_BYTES + list_bytes(lists) + step_digits)
}

/// The rules of `robot`, saved with `header`, as a person reads them: what
/// `show` prints and `train` writes to `rules.txt`.
pub(crate) fn readable<S: Strength, R: Robot<S>>(header: &Header, robot: &R) -> String {
    let mut text = rules_text::text(
        &title(header, robot.wiring()),
        robot.wiring(),
        &robot.systems(header.inputs),
    );
    text.push_str(&xcs_text(&robot.xcs_populations()));
    text
}

/// The XCS nodes' populations as text, after the classifier systems'.
pub(crate) fn xcs_text(populations: &[XcsPopulation]) -> String {
    let mut out = String::new();
    for population in populations {
        let _ = writeln!(
            out,
            "\n{} on XCS: {} micro-classifiers in {} macro-classifiers; the condition reads the list's payloads, entry 0 first, position 0 first\ncondition : action  prediction  error  fitness  numerosity  experience",
            population.node.name(),
            population.micro,
            population.classifiers.len(),
        );
        let moves = matches!(
            population.actions,
            PassThrough::LITERAL | PassThrough::ACTIONS
        );
        if moves {
            out.push_str(
                "action: the move posted, as the trace writes moves (the direction's 3 bits, then \
                 the speed bit, 1 for two steps)",
            );
            if population.actions == PassThrough::ACTIONS {
                out.push_str("; # a field taken from the move on the list (pass-through)");
            }
            out.push('\n');
        }
        // Indented, as the classifier systems' rows are: a condition
        // starting with `#` must not read as a heading.
        for c in &population.classifiers {
            let action = match moves {
                true => move_action(c.action),
                false => c.action.to_string(),
            };
            let _ = writeln!(
                out,
                "    {} : {}  {:.1}  {:.1}  {:.3}  {}  {}",
                c.condition.with_len(population.width),
                action,
                c.prediction,
                c.error,
                c.fitness,
                c.numerosity,
                c.experience,
            );
        }
    }
    out
}

/// An XCS action of a node that posts moves, as the move it posts: its 4
/// bits as the trace writes them (position 0 first), `#` for a bit
/// [`PassThrough::post`] takes from the move on the list, which shows as a
/// bit that follows a listed move of all zeros and one of all ones.
fn move_action(action: u8) -> String {
    let (zeros, ones) = (
        PassThrough::post(action, 0),
        PassThrough::post(action, 0b1111),
    );
    (0..MOVE_BITS)
        .map(
            |position| match (zeros >> position & 1, ones >> position & 1) {
                (0, 0) => '0',
                (1, 1) => '1',
                _ => '#',
            },
        )
        .collect()
}

/// The nodes on XCS and how they are set, as `train --json` and `show
/// --json` give them.
pub(crate) fn xcs_setting_json(xcs: &XcsNodes) -> Value {
    let p_hash: serde_json::Map<String, Value> = xcs
        .p_hash_at
        .present()
        .map(|(node, p)| (node.name().to_string(), json!(p)))
        .collect();
    json!({
        "nodes": xcs.nodes.iter().map(Node::name).collect::<Vec<_>>(),
        "params": xcs.params,
        "p_hash_at": p_hash,
        "pass_through": xcs.pass_through,
    })
}

/// The XCS nodes' populations as JSON: per node, its size and every
/// macro-classifier.
pub(crate) fn xcs_json(populations: &[XcsPopulation]) -> Value {
    populations
        .iter()
        .map(|population| {
            let classifiers: Vec<Value> = population
                .classifiers
                .iter()
                .map(|c| {
                    json!({
                        "condition": c.condition.with_len(population.width).to_string(),
                        "action": c.action, "prediction": c.prediction, "error": c.error,
                        "fitness": c.fitness, "numerosity": c.numerosity, "experience": c.experience,
                    })
                })
                .collect();
            json!({
                "node": population.node.name(),
                "actions": population.actions,
                "micro_classifiers": population.micro,
                "classifiers": classifiers,
            })
        })
        .collect()
}

/// The first line of a rules file's text; `wiring`: the hierarchy's.
pub(crate) fn title(header: &Header, wiring: Option<Wiring>) -> String {
    let inputs = match (header.mode, wiring) {
        (TrainMode::Monolithic, _) | (_, None) => String::new(),
        (_, Some(wiring)) => format!(
            ", level-1 inputs {}, {} wiring",
            header.inputs.name(),
            wiring.name()
        ),
    };
    format!(
        "rules of a {} controller: {} strengths, seed {}, {} training steps{inputs}",
        header.mode.name(),
        header.numeric,
        header.seed,
        header.steps,
    )
}

/// `0.1234`, or `-` for nothing counted.
pub(crate) fn ratio_cell(ratio: Option<f64>) -> String {
    ratio.map_or_else(|| "-".to_string(), |r| format!("{r:.4}"))
}

/// Each phase's cumulative and window ratios, `None` while no cycle has run
/// yet (a zero-step run): the ratios count the cycles since the start.
fn running_ratios(phases: &[PhaseReport]) -> Vec<(Option<f64>, Option<f64>)> {
    let mut cycles = 0;
    phases
        .iter()
        .map(|p| {
            cycles += p.steps;
            let ran = cycles > 0;
            (
                ran.then_some(p.cumulative_ratio),
                ran.then_some(p.window_ratio),
            )
        })
        .collect()
}

/// The world the frozen evaluations run in: `eval --rules` repeats it by default.
pub fn evaluation_world(config: &TrainConfig) -> String {
    format!(
        "{}, seed {}, {} frozen cycles",
        config.map_name,
        evaluation_seed(config.seed),
        config.eval_steps
    )
}

/// Where the evaluation seed of a training seeded `seed` comes from, and
/// how to get its world again.
pub(crate) fn seed_origin(seed: u64) -> String {
    format!("from --seed {seed}: evaluation_seed({seed}), which eval of its rules takes by default")
}

/// The lines above `train`'s table: what was run, on which map, in which worlds.
pub fn run_description(numeric: Numeric, config: &TrainConfig) -> String {
    let varies = &config.variation;
    let mut variation = Vec::new();
    if varies.relocate {
        variation.push("the goal and the lair move".to_string());
    }
    if varies.random_maps {
        variation.push("every other episode runs on a generated map".into());
    }
    if !varies.maps.is_empty() {
        variation.push(format!("{} more maps in turn", varies.maps.len()));
    }
    let variation = match variation.is_empty() {
        true => "it does not vary".to_string(),
        false => variation.join(", "),
    };
    let xcs = match config.xcs.nodes.is_empty() {
        true => String::new(),
        false => format!(
            ", XCS at {} (N {}{}{})",
            config
                .xcs
                .nodes
                .iter()
                .map(Node::name)
                .collect::<Vec<_>>()
                .join(", "),
            config.xcs.params.max_population,
            config
                .xcs
                .p_hash_at
                .present()
                .map(|(node, p)| format!(", P# {p} at {}", node.name()))
                .collect::<String>(),
            if config.xcs.pass_through {
                ""
            } else {
                ", literal moves only"
            }
        ),
    };
    format!(
        "train: {} mode, {} steps, {} strengths, seed {}, level-1 inputs {}, {} wiring{xcs}\n\
         training world: {} ({}x{}); while a system learns, {variation}\n\
         evaluation world: {}, seed {} ({}), {} frozen cycles\n",
        config.mode.name(),
        config.steps,
        numeric.name(),
        config.seed,
        config.inputs.name(),
        config.wiring.name(),
        config.map_name,
        config.map.width(),
        config.map.height(),
        config.map_name,
        evaluation_seed(config.seed),
        seed_origin(config.seed),
        config.eval_steps,
    )
}

/// What the columns of [`table`] count, one entry per column, wrapped to
/// a terminal's width.
pub fn legend(config: &TrainConfig) -> String {
    let entries = [
        ("steps", "cycles of the phase".to_string()),
        (
            "driver",
            format!(
                "who moved the robot in the training world: teacher (the trainer: the \
                 teacher's correct move, or a random one {:.0}% of the time) or \
                 controller (its own move)",
                f64::from(config.trainer_random) * 100.0
            ),
        ),
        (
            "cumulative",
            "correct moves of the controller's own output over every cycle since \
             training began: all phases so far, in the training world, judged even \
             while the trainer moved the robot; - before any cycle"
                .into(),
        ),
        (
            "window",
            format!(
                "the same over the last {} cycles; the speed of learning below is the cycle \
                 at which it first reached 0.95 and 0.99, counted from cycle 0, and the \
                 cumulative ratio over the learning phases alone (the cumulative ratio of \
                 the last phase counts the frozen operation phase too, so it grows with \
                 --steps)",
                config.window
            ),
        ),
        (
            "exploit",
            format!(
                "the whole controller frozen after the phase, moving the robot itself in \
                 the evaluation world ({}): its correct-move ratio. In modular mode, \
                 after level 1 SELECT and FINAL are still untrained and choose the \
                 moves, so exploit can be low while the level-1 systems' own ratios are \
                 high. The evaluation row is the last phase's: the figure eval gives \
                 for out/rules.lcsr by default",
                evaluation_world(config)
            ),
        ),
        (
            "catches",
            "objects caught in the phase, a lost one too; losses: episodes not ended \
             by a catch in which the object reached the lost radius"
                .into(),
        ),
        (
            "own ratio",
            "each system's own output against the teacher's answer for its behaviour, \
             over the phase's cycles (evaluation: the frozen cycles); - for a system \
             the controller lacks"
                .into(),
        ),
        (
            "specificity",
            "each system's mean share of condition positions that are not #".into(),
        ),
        ("task", task_legend()),
    ];
    legend_of(&entries)
}

/// A legend: each entry's term, then its text wrapped to 92 columns
/// under an indent of 12 columns, or of the longest term and a space
/// (train's, eval's, mux's and maze's).
pub fn legend_of<T: AsRef<str>>(entries: &[(&str, T)]) -> String {
    const WIDTH: usize = 92;
    let indent = entries
        .iter()
        .map(|(name, _)| name.len() + 1)
        .max()
        .unwrap_or(0)
        .max(12);
    let mut out = String::new();
    for (name, text) in entries {
        let mut line = format!("{name:<indent$}");
        for word in text.as_ref().split(' ') {
            if line.len() + word.len() >= WIDTH && line.len() > indent {
                let _ = writeln!(out, "{}", line.trim_end());
                line = " ".repeat(indent);
            }
            line.push_str(word);
            line.push(' ');
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
    out
}

/// The per-phase table, and each system's own ratio in every phase.
pub fn table(outcome: &TrainOutcome) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9} {:>8} {:>7}",
        "phase", "steps", "driver", "cumulative", "window", "exploit", "catches", "losses"
    );
    for (p, (cumulative, window)) in outcome.phases.iter().zip(running_ratios(&outcome.phases)) {
        let driver = match p.driver {
            Driver::Teacher => "teacher",
            Driver::Controller => "controller",
        };
        let _ = writeln!(
            out,
            "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9.4} {:>8} {:>7}",
            p.name,
            p.steps,
            driver,
            ratio_cell(cumulative),
            ratio_cell(window),
            p.exploit_ratio,
            p.catches,
            p.losses
        );
    }
    let e = &outcome.evaluation;
    let _ = writeln!(
        out,
        "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9.4} {:>8} {:>7}",
        "evaluation",
        e.steps(),
        "controller",
        "-",
        "-",
        e.ratio(),
        e.catches,
        e.losses
    );
    let _ = write!(out, "\n{:<11}", "own ratio");
    for node in Node::ALL {
        let _ = write!(out, " {:>8}", node.name());
    }
    for p in &outcome.phases {
        let _ = write!(out, "\n{:<11}", p.name);
        for tally in p.node_ratios.0.values() {
            let _ = write!(out, " {:>8}", ratio_cell(tally.ratio()));
        }
    }
    let _ = write!(out, "\n{:<11}", "evaluation");
    for tally in e.nodes.values() {
        let _ = write!(out, " {:>8}", ratio_cell(tally.ratio()));
    }
    let _ = write!(out, "\n{:<11}", "specificity");
    for s in outcome.specificity.values() {
        let _ = write!(out, " {:>8}", ratio_cell(s.map(f64::from)));
    }
    let arith = total_arith(&outcome.stats);
    let _ = writeln!(
        out,
        "\n\nstrength arithmetic: {} saturations, {} rounding losses (summed over the systems)",
        arith.saturations, arith.rounding_losses
    );
    let speed = &outcome.speed;
    let [to_095, to_099] = speed.cycles_to().map(|at| match at {
        Some(cycle) => format!("cycle {cycle}"),
        None => "never".to_string(),
    });
    let _ = writeln!(
        out,
        "speed of learning: the window ratio ({} moves, from cycle 0) first reached 0.95 at {to_095}, \
         0.99 at {to_099}; correct moves over the learning phases alone {}",
        outcome.window,
        ratio_cell(speed.learning_ratio())
    );
    out.push('\n');
    out + &task_table(&e.task, &outcome.baselines)
}

/// What [`task_table`] counts, for the legend.
pub(crate) fn task_legend() -> String {
    format!(
        "the frozen evaluation as the task goes. catches/1000: objects caught before \
         they were lost per 1000 cycles; to catch: mean cycles from an object's \
         appearance to its catch (- for none); losses: episodes in which the object \
         reached the lost radius, however they ended (a catch of a lost object is a \
         loss); escapes: the lair reached after a loss; stuck: episodes with {STUCK_CYCLES} cycles in a row, none a \
         catch or an escape, on at most {STUCK_CELLS} distinct cells. The controller's, \
         then in the same world, seed and cycles each baseline policy driving: teacher \
         (its lowest correct direction), toward (one step toward the object's bearing), \
         pursuer (the teacher's target and speed along a shortest path on the map), \
         random (seeded). The last line: the controller's catches per 1000 over the \
         teacher's"
    )
}

/// The task figures of a frozen evaluation: the controller's, then each
/// baseline policy's in the same world, then the controller's catch rate
/// as a fraction of the teacher's.
pub fn task_table(controller: &TaskFigures, baselines: &Baselines) -> String {
    let mut out = format!(
        "{:<11} {:>13} {:>9} {:>7} {:>8} {:>6}\n",
        "task", "catches/1000", "to catch", "losses", "escapes", "stuck"
    );
    let rows = std::iter::once(("controller", controller)).chain(baselines.named());
    for (name, f) in rows {
        let to_catch = f
            .mean_cycles_to_catch()
            .map_or_else(|| "-".to_string(), |c| format!("{c:.2}"));
        let _ = writeln!(
            out,
            "{name:<11} {:>13.2} {to_catch:>9} {:>7} {:>8} {:>6}",
            f.catches_per_1000(),
            f.losses,
            f.escapes,
            f.stuck_episodes
        );
    }
    let _ = writeln!(
        out,
        "catch rate vs teacher: {}",
        ratio_cell(controller.catch_rate_vs(&baselines.teacher))
    );
    out
}

/// Adds the task figures to `train`'s or `eval`'s JSON: `task` (the
/// controller's), `teacher_task`, `toward_task`, `pursuer_task`,
/// `random_task`, and `catch_rate_vs_teacher` (`null` when the teacher
/// caught nothing).
pub fn add_task_keys(summary: &mut Value, controller: &TaskFigures, baselines: &Baselines) {
    summary["task"] = json!(controller);
    for (name, figures) in baselines.named() {
        summary[format!("{name}_task")] = json!(figures);
    }
    summary["catch_rate_vs_teacher"] = json!(controller.catch_rate_vs(&baselines.teacher));
}

/// The JSON summary of a training run: its effective settings (the
/// engine's parameters among them), the worlds, and what each phase
/// achieved; a ratio over nothing counted is `null`.
pub fn summary(
    mode: TrainMode,
    numeric: Numeric,
    config: &TrainConfig,
    outcome: &TrainOutcome,
) -> Value {
    let e = &outcome.evaluation;
    let ratios = running_ratios(&outcome.phases);
    let (cumulative, window) = ratios.last().copied().unwrap_or_default();
    let mut phases = json!(outcome.phases);
    for (phase, (cumulative, window)) in phases.as_array_mut().into_iter().flatten().zip(ratios) {
        phase["cumulative_ratio"] = json!(cumulative);
        phase["window_ratio"] = json!(window);
    }
    let mut summary = json!({
        "schema": JSON_SCHEMA,
        "mode": mode.name(),
        "numeric": numeric.name(),
        "inputs": config.inputs.name(),
        "wiring": config.wiring.name(),
        "seed": config.seed,
        "steps": config.steps,
        "map": config.map_name,
        "world": config.world,
        "variation": {
            "relocate": config.variation.relocate,
            "random_maps": config.variation.random_maps,
            "more_maps": config.variation.maps.len(),
        },
        "evaluation_world": {
            "map": config.map_name,
            "seed": evaluation_seed(config.seed),
            "cycles": config.eval_steps,
        },
        "training": {
            "reward": config.reward,
            "penalty": config.penalty,
            "reward_at": config.reward_at.name(),
            "cycle_cost": config.cycle_cost,
            "shaping": config.shaping,
            "trainer_random": config.trainer_random,
            "window": config.window,
        },
        "params": outcome.params,
        "xcs": xcs_setting_json(&config.xcs),
        "exploit_correct_ratio": e.ratio(),
        "cumulative_correct_ratio": cumulative,
        "learning_correct_ratio": outcome.speed.learning_ratio(),
        "cycles_to_095": outcome.speed.cycles_to()[0],
        "cycles_to_099": outcome.speed.cycles_to()[1],
        "window_correct_ratio": window,
        "eval_steps": e.steps(),
        "catches": e.catches,
        "losses": e.losses,
        "node_exploit_ratios": PerNode(e.nodes),
        "specificity": PerNode(outcome.specificity),
        "saturations": total_arith(&outcome.stats).saturations,
        "rounding_losses": total_arith(&outcome.stats).rounding_losses,
        "phases": phases,
    });
    add_task_keys(&mut summary, &e.task, &outcome.baselines);
    summary
}
