//! Rule bases as a person reads them: each system's copies of a rule merged
//! with a count, strongest first, every field of a condition and of the
//! action decoded into words, and how general each rule is.
//!
//! The decoding restates no bit layout: a system's *vocabulary*, every
//! message its list can hold with what that message says, is built by running
//! `lcs_nostd`'s own encoders (the views and lists of
//! [`lcs_nostd::robot::wiring`], [`Percept::to_message`],
//! [`Move::to_message`]) over every input. A condition then means the
//! messages of the vocabulary it matches, and an action what the rule posts
//! for each of them ([`Classifier::post`]).
//!
//! `AVOID` senses in the frame of the intended move, and `FINAL` reads
//! whether the intended direction is blocked: their directions are named
//! relative to the intended move (`ahead`, `ahead right`, ... `ahead left`).

use lcs_nostd::robot::wiring::{
    avoid_move, avoid_view, chase_view, escape_view, final_list, select_list,
};
use lcs_nostd::robot::{source_of, Direction, Inputs, Move, Node, Percept, Source, MOVE_BITS};
use lcs_nostd::{Classifier, Message, MessageList, RuleBase, Shape, Strength, Ternary};
use serde_json::{json, Value as Json};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// Which list a system reads and what it posts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// One of the hierarchy's systems, its level 1 reading `Inputs`.
    Node(Node, Inputs),
    /// The monolithic baseline: the whole detector message, a move.
    Monolithic,
}

/// One system's rules as saved, strengths as `f32`.
pub struct SystemRules {
    /// The system's name.
    pub name: &'static str,
    /// What its messages are.
    pub view: View,
    /// Its classifiers' widths.
    pub shape: Shape,
    /// How many classifiers it holds at most.
    pub capacity: usize,
    /// Its classifiers.
    pub rules: Vec<Classifier<f32>>,
}

impl SystemRules {
    /// The system `name` reading `view`, holding `rules`.
    pub fn new<S: Strength, const N: usize>(
        name: &'static str,
        view: View,
        rules: &RuleBase<S, N>,
    ) -> Self {
        Self {
            name,
            view,
            shape: rules.shape,
            capacity: N,
            rules: rules
                .classifiers
                .iter()
                .map(|c| Classifier {
                    conditions: c.conditions,
                    action: c.action,
                    strength: c.strength.to_f32(),
                })
                .collect(),
        }
    }
}

/// What a field of a message is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Field {
    Object,
    Lair,
    Obstacle(Direction),
    Emergency,
    Lost,
    Direction,
    Speed,
    /// `AVOID`'s action: the way it posts, relative to the intended move.
    Way,
}

/// A field's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Value {
    Bearing(Direction),
    Flag(bool),
    Steps(u8),
}

/// Directions relative to the intended move, by clockwise steps from it.
const RELATIVE: [&str; 8] = [
    "ahead",
    "ahead right",
    "right",
    "behind right",
    "behind",
    "behind left",
    "left",
    "ahead left",
];

/// The frame that makes north the intended move: `AVOID`'s and `FINAL`'s
/// messages are built for this intended move and read in words relative to it.
const AHEAD: Move = Move {
    direction: Direction::N,
    speed: 1,
};

fn bearing(direction: Direction, relative: bool) -> &'static str {
    if relative {
        RELATIVE[direction.index() as usize]
    } else {
        direction.name()
    }
}

impl Field {
    fn name(self, relative: bool) -> String {
        match self {
            Field::Object => "object".into(),
            Field::Lair => "lair".into(),
            Field::Obstacle(d) => format!("obstacle {}", bearing(d, relative)),
            Field::Emergency => "emergency".into(),
            Field::Lost => "lost".into(),
            Field::Direction => "direction".into(),
            Field::Speed => "speed".into(),
            Field::Way => "way".into(),
        }
    }
}

impl Value {
    fn label(self, relative: bool) -> String {
        match self {
            Value::Bearing(d) => bearing(d, relative).into(),
            Value::Flag(set) => if set { "yes" } else { "no" }.into(),
            Value::Steps(n) => n.to_string(),
        }
    }
}

/// A message a list can hold and what it says.
struct Entry {
    message: Message,
    /// Its poster, on a list that tags its messages.
    source: Option<Source>,
    fields: Vec<(Field, Value)>,
    /// Directions relative to the intended move.
    relative: bool,
}

fn percept_fields(p: &Percept) -> Vec<(Field, Value)> {
    let mut fields = vec![
        (Field::Object, Value::Bearing(p.object)),
        (Field::Lair, Value::Bearing(p.lair)),
    ];
    fields.extend(Direction::ALL.map(|d| (Field::Obstacle(d), Value::Flag(p.blocked(d)))));
    fields.push((Field::Emergency, Value::Flag(p.emergency)));
    fields.push((Field::Lost, Value::Flag(p.lost)));
    fields
}

fn move_fields(m: Move) -> Vec<(Field, Value)> {
    vec![
        (Field::Direction, Value::Bearing(m.direction)),
        (Field::Speed, Value::Steps(m.normalized().speed)),
    ]
}

/// Every percept, decoded from every detector message.
fn all_percepts() -> impl Iterator<Item = Percept> {
    (0..=u32::from(u16::MAX))
        .filter_map(|bits| Message::new(bits, lcs_nostd::robot::PERCEPT_BITS).ok())
        .filter_map(Percept::from_message)
}

fn all_moves() -> impl Iterator<Item = Move> {
    Direction::ALL
        .into_iter()
        .flat_map(|direction| [1, 2].map(|speed| Move { direction, speed }))
}

/// `samples` (a message and the input it was built from) grouped by
/// message, each keeping the fields it determines: those equal in all its
/// samples. A field the message does not carry varies and is dropped.
fn entries(
    samples: impl Iterator<Item = (Message, Vec<(Field, Value)>)>,
    tagged: bool,
    relative: bool,
) -> Vec<Entry> {
    // Per message: each field's value while all samples agree, `None` once they differ.
    type Agreed = Vec<(Field, Option<Value>)>;
    let mut groups: BTreeMap<u32, (Message, Agreed)> = BTreeMap::new();
    for (message, fields) in samples {
        let group = groups
            .entry(message.bits())
            .or_insert_with(|| (message, fields.iter().map(|&(f, v)| (f, Some(v))).collect()));
        for ((_, kept), (_, value)) in group.1.iter_mut().zip(&fields) {
            if *kept != Some(*value) {
                *kept = None;
            }
        }
    }
    groups
        .into_values()
        .map(|(message, fields)| Entry {
            message,
            source: if tagged {
                source_of(message, MOVE_BITS)
            } else {
                None
            },
            fields: fields
                .into_iter()
                .filter_map(|(f, v)| Some((f, v?)))
                .collect(),
            relative,
        })
        .collect()
}

/// The vocabulary of a coordinator whose list `list` builds from a percept
/// and two moves: the first two messages carry the moves, the third the
/// detector bits.
fn coordinator(
    list: impl Fn(&Percept, Move, Move) -> MessageList<3>,
    relative: bool,
) -> Vec<Entry> {
    let base = Percept {
        object: Direction::N,
        lair: Direction::N,
        obstacles: 0,
        emergency: false,
        lost: false,
    };
    let slot = |k: usize, make: &dyn Fn(Move) -> MessageList<3>| {
        all_moves()
            .map(|m| (make(m).as_slice()[k], move_fields(m)))
            .collect::<Vec<_>>()
    };
    let mut vocabulary = entries(slot(0, &|m| list(&base, m, AHEAD)).into_iter(), true, false);
    vocabulary.extend(entries(
        slot(1, &|m| list(&base, AHEAD, m)).into_iter(),
        true,
        false,
    ));
    vocabulary.extend(entries(
        all_percepts().map(|p| (list(&p, AHEAD, AHEAD).as_slice()[2], percept_fields(&p))),
        true,
        relative,
    ));
    vocabulary
}

/// Every message `view`'s list can hold.
fn vocabulary(view: View) -> Vec<Entry> {
    let detectors = |view_of: &dyn Fn(&Percept) -> Message, relative| {
        entries(
            all_percepts().map(|p| (view_of(&p), percept_fields(&p))),
            false,
            relative,
        )
    };
    match view {
        View::Monolithic => detectors(&|p| p.to_message(), false),
        View::Node(Node::Chase, inputs) => detectors(&|p| chase_view(p, inputs), false),
        View::Node(Node::Escape, inputs) => detectors(&|p| escape_view(p, inputs), false),
        View::Node(Node::Avoid, inputs) => detectors(&|p| avoid_view(p, AHEAD, inputs), true),
        View::Node(Node::Select, _) => coordinator(select_list, false),
        View::Node(Node::Final, _) => coordinator(final_list, true),
    }
}

/// The values of a field a condition admits.
#[derive(Clone, Debug, PartialEq)]
enum Admits {
    /// Every value the field takes.
    Any,
    Only(BTreeSet<Value>),
}

/// What a condition asks of the messages of one source.
struct Reading {
    source: Option<Source>,
    fields: Vec<(Field, Admits)>,
    relative: bool,
}

/// What `condition` (of `bits` positions) asks, per source whose messages it matches.
fn read(condition: Ternary, bits: u8, vocabulary: &[Entry]) -> Vec<Reading> {
    let condition = condition.with_len(bits);
    let mut sources: Vec<Option<Source>> = Vec::new();
    for entry in vocabulary {
        if !sources.contains(&entry.source) {
            sources.push(entry.source);
        }
    }
    sources
        .into_iter()
        .filter_map(|source| {
            let group: Vec<&Entry> = vocabulary.iter().filter(|e| e.source == source).collect();
            let matched: Vec<&Entry> = group
                .iter()
                .copied()
                .filter(|e| condition.matches(e.message))
                .collect();
            let first = matched.first()?;
            let values = |entries: &[&Entry], field: Field| -> BTreeSet<Value> {
                entries
                    .iter()
                    .flat_map(|e| {
                        e.fields
                            .iter()
                            .filter(|(f, _)| *f == field)
                            .map(|&(_, v)| v)
                    })
                    .collect()
            };
            let fields = first
                .fields
                .iter()
                .map(|&(field, _)| {
                    let admitted = values(&matched, field);
                    let admits = if admitted == values(&group, field) {
                        Admits::Any
                    } else {
                        Admits::Only(admitted)
                    };
                    (field, admits)
                })
                .collect();
            Some(Reading {
                source,
                fields,
                relative: first.relative,
            })
        })
        .collect()
}

fn source_name(source: Option<Source>) -> Option<String> {
    source.map(|s| match s {
        Source::Detectors => "detectors".into(),
        Source::System(node) => format!("{}'s move", node.name()),
    })
}

fn values_text(values: &BTreeSet<Value>, relative: bool) -> String {
    values
        .iter()
        .map(|v| v.label(relative))
        .collect::<Vec<_>>()
        .join("|")
}

impl Reading {
    /// `object E|SE, emergency any`; obstacle rings as `blocked ahead, free left`.
    fn text(&self) -> String {
        let (mut parts, mut blocked, mut free) = (Vec::new(), Vec::new(), Vec::new());
        let mut ring_any = false;
        for (field, admits) in &self.fields {
            match (field, admits) {
                (Field::Obstacle(_), Admits::Any) => ring_any = true,
                (Field::Obstacle(d), Admits::Only(values)) => {
                    let name = bearing(*d, self.relative);
                    match values.iter().next() {
                        Some(Value::Flag(true)) => blocked.push(name),
                        _ => free.push(name),
                    }
                }
                (_, Admits::Any) => parts.push(format!("{} any", field.name(self.relative))),
                (_, Admits::Only(values)) => parts.push(format!(
                    "{} {}",
                    field.name(self.relative),
                    values_text(values, self.relative)
                )),
            }
        }
        if !blocked.is_empty() {
            parts.push(format!("blocked {}", blocked.join(" + ")));
        }
        if !free.is_empty() {
            parts.push(format!("free {}", free.join(" + ")));
        }
        if ring_any && blocked.is_empty() && free.is_empty() {
            parts.push("obstacles any".into());
        }
        let all_any = self.fields.iter().all(|(_, a)| *a == Admits::Any);
        match (source_name(self.source), all_any) {
            (Some(source), true) => format!("{source} any"),
            (Some(source), false) => format!("{source} {}", parts.join(", ")),
            (None, true) => "any message".into(),
            (None, false) => parts.join(", "),
        }
    }

    fn json(&self) -> Json {
        let fields: serde_json::Map<String, Json> = self
            .fields
            .iter()
            .map(|(field, admits)| {
                let value = match admits {
                    Admits::Any => json!("any"),
                    Admits::Only(values) => {
                        json!(values
                            .iter()
                            .map(|v| v.label(self.relative))
                            .collect::<Vec<_>>())
                    }
                };
                (field.name(self.relative), value)
            })
            .collect();
        let source = self.source.map(|s| match s {
            Source::Detectors => "detectors",
            Source::System(node) => node.name(),
        });
        json!({ "source": source, "fields": fields })
    }
}

/// What a rule posts, for each message its first condition matches.
struct Posting {
    /// Each action field's values.
    fields: Vec<(Field, BTreeSet<Value>)>,
    /// The condition field every posted direction equals (`object`, say), when one does.
    direction_from: Option<Field>,
    /// Every posted move is the matched message's own, posted by these systems.
    forwards: Option<Vec<Node>>,
    /// Every posted speed is 2 in an emergency and 1 otherwise.
    speed_from_emergency: bool,
    relative: bool,
}

fn posting(rule: &Classifier<f32>, shape: Shape, view: View, vocabulary: &[Entry]) -> Posting {
    let condition = rule.conditions[0].with_len(shape.condition_bits());
    let matched: Vec<&Entry> = vocabulary
        .iter()
        .filter(|e| condition.matches(e.message))
        .collect();
    let avoid = view == View::Node(Node::Avoid, Inputs::Needed)
        || view == View::Node(Node::Avoid, Inputs::Full);
    let posted: Vec<(Vec<(Field, Value)>, &Entry)> = matched
        .iter()
        .filter_map(|&e| {
            let message = rule.post(e.message.bits(), shape);
            let fields = if avoid {
                vec![(
                    Field::Way,
                    Value::Bearing(avoid_move(message, AHEAD).direction),
                )]
            } else {
                move_fields(Move::from_message(message)?)
            };
            Some((fields, e))
        })
        .collect();
    let mut fields: Vec<(Field, BTreeSet<Value>)> = Vec::new();
    for (posted_fields, _) in &posted {
        for &(field, value) in posted_fields {
            match fields.iter_mut().find(|(f, _)| *f == field) {
                Some((_, values)) => {
                    values.insert(value);
                }
                None => fields.push((field, BTreeSet::from([value]))),
            }
        }
    }
    let posted_direction = |fields: &[(Field, Value)]| {
        fields
            .iter()
            .find(|(f, _)| *f == Field::Direction)
            .map(|&(_, v)| v)
    };
    let direction_from = [Field::Object, Field::Lair].into_iter().find(|&from| {
        !posted.is_empty()
            && posted.iter().all(|(fields, entry)| {
                let source = entry
                    .fields
                    .iter()
                    .find(|(f, _)| *f == from)
                    .map(|&(_, v)| v);
                source.is_some() && posted_direction(fields) == source
            })
    });
    let mut posters = Vec::new();
    let forwards = posted.iter().all(|(fields, entry)| match entry.source {
        Some(Source::System(node)) if *fields == entry.fields => {
            if !posters.contains(&node) {
                posters.push(node);
            }
            true
        }
        _ => false,
    });
    let emergency_speed = |fields: &[(Field, Value)], entry: &Entry| {
        let emergency = entry.fields.iter().find(|(f, _)| *f == Field::Emergency);
        let speed = fields.iter().find(|(f, _)| *f == Field::Speed);
        match (emergency, speed) {
            (Some(&(_, Value::Flag(e))), Some(&(_, Value::Steps(s)))) => s == 1 + u8::from(e),
            _ => false,
        }
    };
    let speeds = fields.iter().find(|(f, _)| *f == Field::Speed);
    Posting {
        speed_from_emergency: speeds.is_some_and(|(_, values)| values.len() > 1)
            && posted
                .iter()
                .all(|(fields, entry)| emergency_speed(fields, entry)),
        fields,
        direction_from,
        forwards: (forwards && !posters.is_empty()).then_some(posters),
        relative: avoid,
    }
}

impl Posting {
    fn text(&self) -> String {
        if let Some(posters) = &self.forwards {
            let names: Vec<String> = posters.iter().map(|n| format!("{}'s", n.name())).collect();
            return format!("forward {} move", names.join(" or "));
        }
        if self.fields.is_empty() {
            return "nothing".into();
        }
        self.fields
            .iter()
            .map(|(field, values)| match (field, self.direction_from) {
                (Field::Direction, Some(from)) => {
                    format!("direction toward the {}", from.name(false))
                }
                (Field::Way, _) => format!("go {} of the intended move", values_text(values, true)),
                (Field::Speed, _) if self.speed_from_emergency => {
                    "speed 2 in an emergency, else 1".into()
                }
                _ => format!(
                    "{} {}",
                    field.name(self.relative),
                    values_text(values, self.relative)
                ),
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn json(&self) -> Json {
        let fields: serde_json::Map<String, Json> = self
            .fields
            .iter()
            .map(|(field, values)| {
                let labels: Vec<String> = values.iter().map(|v| v.label(self.relative)).collect();
                (field.name(self.relative), json!(labels))
            })
            .collect();
        json!({
            "fields": fields,
            "direction_from": self.direction_from.map(|f| f.name(false)),
            "forwards": self.forwards.as_ref().map(|posters| posters.iter().map(|n| n.name()).collect::<Vec<_>>()),
        })
    }
}

/// A rule and its copies, decoded.
struct Merged {
    /// The rule as the paper writes it, `01#1 & ##01 : 1#1`.
    pattern: String,
    count: usize,
    /// The strongest copy's strength: the one that bids.
    strength: f32,
    specificity: f32,
    conditions: Vec<Vec<Reading>>,
    action: Posting,
}

impl Merged {
    /// Fields of the conditions that admit every value, and all fields.
    fn generality(&self) -> (usize, usize) {
        let fields = self.conditions.iter().flatten().flat_map(|r| &r.fields);
        fields.fold((0, 0), |(any, all), (_, admits)| {
            (any + usize::from(*admits == Admits::Any), all + 1)
        })
    }

    fn meaning(&self) -> String {
        let conditions: Vec<String> = self
            .conditions
            .iter()
            .map(|readings| match readings.as_slice() {
                [] => "never (matches no message)".to_string(),
                _ => readings
                    .iter()
                    .map(Reading::text)
                    .collect::<Vec<_>>()
                    .join(" or "),
            })
            .collect();
        format!(
            "if {} then {}",
            conditions.join(" and "),
            self.action.text()
        )
    }
}

fn pattern(rule: &Classifier<f32>, shape: Shape) -> String {
    let conditions: Vec<String> = rule.conditions[..shape.conditions() as usize]
        .iter()
        .map(|c| c.with_len(shape.condition_bits()).to_string())
        .collect();
    format!(
        "{} : {}",
        conditions.join(" & "),
        rule.action.with_len(shape.action_bits())
    )
}

/// `system`'s rules merged and decoded, strongest first.
fn merged(system: &SystemRules) -> Vec<Merged> {
    let vocabulary = vocabulary(system.view);
    let shape = system.shape;
    let mut copies: BTreeMap<String, (usize, &Classifier<f32>)> = BTreeMap::new();
    for rule in &system.rules {
        let (count, strongest) = copies.entry(pattern(rule, shape)).or_insert((0, rule));
        *count += 1;
        if rule.strength > strongest.strength {
            *strongest = rule;
        }
    }
    let mut rules: Vec<Merged> = copies
        .into_iter()
        .map(|(pattern, (count, rule))| Merged {
            pattern,
            count,
            strength: rule.strength,
            specificity: rule.specificity(shape),
            conditions: rule.conditions[..shape.conditions() as usize]
                .iter()
                .map(|&c| read(c, shape.condition_bits(), &vocabulary))
                .collect(),
            action: posting(rule, shape, system.view, &vocabulary),
        })
        .collect();
    rules.sort_by(|a, b| b.strength.total_cmp(&a.strength));
    rules
}

/// The rule bases as text: `title`, a legend, then per system one line per
/// distinct rule, strongest first. No line starts with `#`, so a condition
/// such as `##01` never reads as a heading.
pub fn text(title: &str, systems: &[SystemRules]) -> String {
    let mut out = format!("{title}\n");
    out.push_str(
        "count: copies of the rule merged; strength: the strongest copy's; \
         specific: share of condition positions not #; any: condition fields that \
         take every value (e.g. 2/2: matches every message)\n",
    );
    for system in systems {
        let rules = merged(system);
        let _ = writeln!(
            out,
            "\n{}: {} classifiers as {} distinct rules (capacity {})",
            system.name,
            system.rules.len(),
            rules.len(),
            system.capacity
        );
        let width = rules.iter().map(|r| r.pattern.len()).max().unwrap_or(4);
        let _ = writeln!(
            out,
            "{:>7} {:>10} {:>8} {:>5}  {:<width$}  meaning",
            "count", "strength", "specific", "any", "rule"
        );
        for rule in &rules {
            let (any, all) = rule.generality();
            let _ = writeln!(
                out,
                "{:>7} {:>10.3} {:>8.2} {:>5}  {:<width$}  {}",
                rule.count,
                rule.strength,
                rule.specificity,
                format!("{any}/{all}"),
                rule.pattern,
                rule.meaning()
            );
        }
    }
    out
}

/// The rule bases as one JSON object: per system its counts and its
/// distinct rules, strongest first, each decoded.
pub fn json(systems: &[SystemRules]) -> Json {
    let systems: serde_json::Map<String, Json> = systems
        .iter()
        .map(|system| {
            let rules: Vec<Json> = merged(system)
                .iter()
                .map(|rule| {
                    let (any, all) = rule.generality();
                    json!({
                        "rule": rule.pattern,
                        "count": rule.count,
                        "strength": rule.strength,
                        "specificity": rule.specificity,
                        "any_fields": any,
                        "fields": all,
                        "conditions": rule.conditions.iter()
                            .map(|readings| readings.iter().map(Reading::json).collect::<Vec<_>>())
                            .collect::<Vec<_>>(),
                        "action": rule.action.json(),
                        "meaning": rule.meaning(),
                    })
                })
                .collect();
            let value = json!({
                "classifiers": system.rules.len(),
                "capacity": system.capacity,
                "rules": rules,
            });
            (system.name.to_string(), value)
        })
        .collect();
    Json::Object(systems)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system(view: View, shape: Shape, rules: &[(&str, f32)]) -> SystemRules {
        SystemRules {
            name: "TEST",
            view,
            shape,
            capacity: 8,
            rules: rules
                .iter()
                .map(|&(text, strength)| Classifier::parse(text, strength).unwrap())
                .collect(),
        }
    }

    fn chase(rules: &[(&str, f32)]) -> SystemRules {
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed).unwrap()[0];
        system(View::Node(Node::Chase, Inputs::Needed), shape, rules)
    }

    #[test]
    fn copies_merge_with_a_count_and_the_strongest_first() {
        let rules = merged(&chase(&[
            ("0100 : 0100", 5.0),
            ("#### : ####", 7.0),
            ("0100 : 0100", 9.0),
        ]));
        let counts: Vec<_> = rules
            .iter()
            .map(|r| (r.pattern.as_str(), r.count))
            .collect();
        assert_eq!(counts, [("0100 : 0100", 2), ("#### : ####", 1)]);
        assert_eq!(rules[0].strength, 9.0);
        assert_eq!(rules.iter().map(|r| r.count).sum::<usize>(), 3);
    }

    #[test]
    fn chase_fields_read_as_bearing_and_emergency() {
        let rules = merged(&chase(&[("010# : ####", 1.0), ("0100 : 1101", 1.0)]));
        let general = rules
            .iter()
            .find(|r| r.pattern.starts_with("010#"))
            .unwrap();
        assert_eq!(
            general.meaning(),
            "if object E, emergency any then direction toward the object, \
             speed 2 in an emergency, else 1"
        );
        assert_eq!(general.generality(), (1, 2));
        let exact = rules
            .iter()
            .find(|r| r.pattern.starts_with("0100"))
            .unwrap();
        assert_eq!(
            exact.meaning(),
            "if object E, emergency no then direction W, speed 2"
        );
        assert_eq!(exact.specificity, 1.0);
    }

    #[test]
    fn avoid_reads_the_ring_facing_the_intended_move() {
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed).unwrap()[2];
        let avoid = system(
            View::Node(Node::Avoid, Inputs::Needed),
            shape,
            &[("10###### : 010", 1.0)],
        );
        assert_eq!(
            merged(&avoid)[0].meaning(),
            "if blocked ahead, free ahead right then go right of the intended move"
        );
    }

    #[test]
    fn coordinators_name_the_poster_of_what_they_forward() {
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed).unwrap()[3];
        let select = system(
            View::Node(Node::Select, Inputs::Needed),
            shape,
            &[("####010 & 01#0000 : ####", 1.0)],
        );
        assert_eq!(
            merged(&select)[0].meaning(),
            "if ESCAPE's move any and detectors emergency no, lost yes then forward ESCAPE's move"
        );
    }

    #[test]
    fn no_line_of_the_text_starts_like_a_heading() {
        let text = text("title", &[chase(&[("##0# : ####", 1.0)])]);
        assert!(text.lines().all(|line| !line.starts_with('#')), "{text}");
        assert!(text.contains("##0# : ####"));
        let json = json(&[chase(&[("##0# : ####", 1.0)])]);
        assert_eq!(json["TEST"]["rules"][0]["count"], 1);
        assert_eq!(
            json["TEST"]["rules"][0]["conditions"][0][0]["fields"]["emergency"],
            "any"
        );
    }
}
