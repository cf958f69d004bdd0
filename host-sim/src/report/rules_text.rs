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
//! Under the engineered wiring `AVOID` senses in the frame of the intended
//! move, and `FINAL` reads whether the intended direction is blocked: their
//! directions are named relative to the intended move (`ahead`, `ahead
//! right`, ... `ahead left`). Under the raw wiring (the default) every list
//! holds detector bits and moves as they are, so `AVOID`'s ring and the move
//! it posts, and `FINAL`'s ring, are named in world directions (`N` ...
//! `NW`), and `AVOID`'s second list entry, `SELECT`'s move, is read like a
//! coordinator's.

use lcs_nostd::robot::wiring::{
    avoid_move, avoid_view, chase_view, escape_view, final_list, raw_avoid_list, raw_final_list,
    remembering, select_list, Suppliers, MAX_LIST,
};
use lcs_nostd::robot::{
    source_of, Direction, Inputs, Move, Node, Percept, Source, Wiring, MOVE_BITS,
};
use lcs_nostd::{Classifier, Condition, Message, MessageList, RuleBase, Shape, Strength};
use serde_json::{json, Value as Json};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// Which list a system reads and what it posts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// One of the hierarchy's systems, its level 1 reading `Inputs`, its
    /// lists wired by `Wiring`.
    Node(Node, Inputs, Wiring),
    /// As [`View::Node`], the coordinators' lists also holding their own
    /// previous post (`Params::memory`).
    Remembering(Node, Inputs, Wiring),
    /// The monolithic baseline: the whole detector message, a move.
    Monolithic,
}

impl View {
    /// A hierarchy system's view as its node, inputs and wiring, and
    /// whether its list holds its own previous post; `None` for the
    /// monolithic baseline.
    fn of_node(self) -> Option<(Node, Inputs, Wiring, bool)> {
        match self {
            View::Node(node, inputs, wiring) => Some((node, inputs, wiring, false)),
            View::Remembering(node, inputs, wiring) => Some((node, inputs, wiring, true)),
            View::Monolithic => None,
        }
    }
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

impl Value {
    /// The value as a small index: a bearing's 0 to 7, a flag's 0 or 1, a
    /// speed less one; [`Field::value`] reads it back.
    fn index(self) -> u8 {
        match self {
            Value::Bearing(d) => d.index(),
            Value::Flag(set) => u8::from(set),
            Value::Steps(n) => n - 1,
        }
    }
}

impl Field {
    /// The value of this field with [`Value::index`] `index`.
    fn value(self, index: u8) -> Value {
        match self {
            Field::Object | Field::Lair | Field::Direction | Field::Way => {
                Value::Bearing(Direction::wrapping(index))
            }
            Field::Obstacle(_) | Field::Emergency | Field::Lost => Value::Flag(index == 1),
            Field::Speed => Value::Steps(index + 1),
        }
    }
}

/// The values of a field a set of messages takes: bit `i` for [`Value::index`] `i`.
type ValueSet = u8;

fn values_of(field: Field, set: ValueSet) -> BTreeSet<Value> {
    (0..8)
        .filter(|i| set >> i & 1 == 1)
        .map(|i| field.value(i))
        .collect()
}

/// The messages of one source a list can hold, each carrying the same fields.
struct Group {
    /// Their poster, on a list that tags its messages.
    source: Option<Source>,
    /// Directions relative to the intended move.
    relative: bool,
    fields: Vec<Field>,
    /// Each message and its fields' values, as [`Value::index`]es.
    entries: Vec<(Message, Vec<u8>)>,
    /// Every value each field takes over the group.
    all: Vec<ValueSet>,
}

impl Group {
    fn position(&self, field: Field) -> Option<usize> {
        self.fields.iter().position(|&f| f == field)
    }

    fn matched(&self, condition: Condition) -> impl Iterator<Item = &(Message, Vec<u8>)> {
        self.entries
            .iter()
            .filter(move |(message, _)| condition.matches(*message))
    }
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
/// message, keeping the fields every message determines: those equal in
/// all of its samples. A field the messages do not carry varies and is
/// dropped. `tagged`: the payload width of messages that carry a tag.
fn group(
    samples: impl Iterator<Item = (Message, Vec<(Field, Value)>)>,
    tagged: Option<u8>,
    relative: bool,
) -> Group {
    // Per message: each field's value while all samples agree, `None` once they differ.
    type Agreed = Vec<(Field, Option<Value>)>;
    let mut messages: BTreeMap<u32, (Message, Agreed)> = BTreeMap::new();
    for (message, fields) in samples {
        let agreed = messages
            .entry(message.bits())
            .or_insert_with(|| (message, fields.iter().map(|&(f, v)| (f, Some(v))).collect()));
        for ((_, kept), (_, value)) in agreed.1.iter_mut().zip(&fields) {
            if *kept != Some(*value) {
                *kept = None;
            }
        }
    }
    let Some((first, first_fields)) = messages.values().next() else {
        return Group {
            source: None,
            relative,
            fields: Vec::new(),
            entries: Vec::new(),
            all: Vec::new(),
        };
    };
    let kept: Vec<usize> = (0..first_fields.len())
        .filter(|&i| messages.values().all(|(_, fields)| fields[i].1.is_some()))
        .collect();
    let fields: Vec<Field> = kept.iter().map(|&i| first_fields[i].0).collect();
    let source = tagged.and_then(|payload| source_of(*first, payload));
    let entries: Vec<(Message, Vec<u8>)> = messages
        .values()
        .map(|(message, agreed)| {
            let values = kept
                .iter()
                .filter_map(|&i| agreed[i].1.map(Value::index))
                .collect();
            (*message, values)
        })
        .collect();
    let mut all = vec![0; fields.len()];
    for (_, values) in &entries {
        for (set, value) in all.iter_mut().zip(values) {
            *set |= 1 << value;
        }
    }
    Group {
        source,
        relative,
        fields,
        entries,
        all,
    }
}

/// The vocabulary of coordinator `node`, whose list `list` builds from a
/// percept and two moves: the first two messages carry the moves, the third
/// the detector bits, and a fourth, with `memory` (`Params::memory`), its
/// own previous move; payloads of `payload` bits.
fn coordinator(
    (node, memory): (Node, bool),
    list: impl Fn(&Percept, Move, Move) -> (MessageList<MAX_LIST>, Suppliers),
    payload: u8,
    relative: bool,
) -> Vec<Group> {
    let base = Percept {
        object: Direction::N,
        lair: Direction::N,
        obstacles: 0,
        emergency: false,
        lost: false,
    };
    let slot = |k: usize, make: &dyn Fn(Move) -> (MessageList<MAX_LIST>, Suppliers)| {
        let samples: Vec<_> = all_moves()
            .map(|m| (make(m).0.as_slice()[k], move_fields(m)))
            .collect();
        group(samples.into_iter(), Some(payload), false)
    };
    let mut groups = vec![
        slot(0, &|m| list(&base, m, AHEAD)),
        slot(1, &|m| list(&base, AHEAD, m)),
        group(
            all_percepts().map(|p| (list(&p, AHEAD, AHEAD).0.as_slice()[2], percept_fields(&p))),
            Some(payload),
            relative,
        ),
    ];
    if memory {
        groups.push(slot(3, &|m| {
            remembering(list(&base, AHEAD, AHEAD), node, m.to_message())
        }));
    }
    groups
}

/// `AVOID`'s vocabulary under the raw wiring: the detectors' entry (the
/// ring, or the whole message), then `SELECT`'s move.
fn raw_avoid(inputs: Inputs) -> Vec<Group> {
    let list = |p: &Percept, m: Move| raw_avoid_list(p, inputs, m).0;
    let payload = lcs_nostd::robot::wiring::raw_avoid_payload(inputs);
    vec![
        group(
            all_percepts().map(|p| (list(&p, AHEAD).as_slice()[0], percept_fields(&p))),
            Some(payload),
            false,
        ),
        group(
            all_moves().map(|m| (list(&NOWHERE, m).as_slice()[1], move_fields(m))),
            Some(payload),
            false,
        ),
    ]
}

/// A percept of all zero bits, the base the vocabularies of moves are built on.
const NOWHERE: Percept = Percept {
    object: Direction::N,
    lair: Direction::N,
    obstacles: 0,
    emergency: false,
    lost: false,
};

/// Every message `view`'s list can hold, by source.
fn vocabulary(view: View) -> Vec<Group> {
    match view.of_node() {
        None => detectors(&|p| p.to_message(), false),
        Some((node, inputs, wiring, memory)) => node_vocabulary(node, inputs, wiring, memory),
    }
}

/// The vocabulary of a list of detector messages, `view_of` each percept.
fn detectors(view_of: &dyn Fn(&Percept) -> Message, relative: bool) -> Vec<Group> {
    vec![group(
        all_percepts().map(|p| (view_of(&p), percept_fields(&p))),
        None,
        relative,
    )]
}

/// `node`'s vocabulary under `inputs` and `wiring`, a coordinator's with its
/// own previous post when `memory`.
fn node_vocabulary(node: Node, inputs: Inputs, wiring: Wiring, memory: bool) -> Vec<Group> {
    match (node, wiring) {
        (Node::Chase, _) => detectors(&|p| chase_view(p, inputs), false),
        (Node::Escape, _) => detectors(&|p| escape_view(p, inputs), false),
        (Node::Avoid, Wiring::Engineered) => detectors(&|p| avoid_view(p, AHEAD, inputs), true),
        (Node::Avoid, Wiring::Raw) => raw_avoid(inputs),
        (Node::Select, _) => coordinator((node, memory), select_list, MOVE_BITS, false),
        (Node::Final, Wiring::Engineered) => {
            coordinator((node, memory), final_list, MOVE_BITS, true)
        }
        (Node::Final, Wiring::Raw) => coordinator(
            (node, memory),
            raw_final_list,
            lcs_nostd::robot::wiring::RAW_FINAL_PAYLOAD,
            false,
        ),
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

/// What `condition` asks, per source whose messages it matches.
fn read(condition: Condition, vocabulary: &[Group]) -> Vec<Reading> {
    vocabulary
        .iter()
        .filter_map(|group| {
            let mut admitted = vec![0; group.fields.len()];
            let mut matched = false;
            for (_, values) in group.matched(condition) {
                matched = true;
                for (set, value) in admitted.iter_mut().zip(values) {
                    *set |= 1 << value;
                }
            }
            let fields = group
                .fields
                .iter()
                .zip(admitted.iter().zip(&group.all))
                .map(|(&field, (&set, &all))| {
                    let admits = match set == all {
                        true => Admits::Any,
                        false => Admits::Only(values_of(field, set)),
                    };
                    (field, admits)
                })
                .collect();
            matched.then_some(Reading {
                source: group.source,
                fields,
                relative: group.relative,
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

fn posting(rule: &Classifier<f32>, shape: Shape, view: View, vocabulary: &[Group]) -> Posting {
    let condition = rule.conditions[0].with_len(shape.condition_bits());
    // Under the engineered wiring AVOID's action is a turn of the intended
    // move; under the raw one it is the move it posts, read as any other.
    let avoid = matches!(
        view.of_node(),
        Some((Node::Avoid, _, Wiring::Engineered, _))
    );
    let (mut directions, mut speeds): (ValueSet, ValueSet) = (0, 0);
    let mut from = [(Field::Object, true), (Field::Lair, true)];
    let (mut forwards, mut posters) = (true, Vec::new());
    let mut speed_from_emergency = true;
    let mut any = false;
    for group in vocabulary {
        let at = |field| group.position(field);
        for (message, values) in group.matched(condition) {
            any = true;
            let posted = rule.post(message.bits(), shape);
            let (direction, speed) = if avoid {
                (avoid_move(posted, AHEAD).direction, None)
            } else {
                match Move::from_message(posted) {
                    Some(m) => (m.direction, Some(m.normalized().speed - 1)),
                    None => continue,
                }
            };
            directions |= 1 << direction.index();
            if let Some(speed) = speed {
                speeds |= 1 << speed;
            }
            for (field, holds) in &mut from {
                *holds &= at(*field).is_some_and(|i| values[i] == direction.index());
            }
            let own = at(Field::Direction)
                .zip(at(Field::Speed))
                .map(|(d, s)| (values[d], Some(values[s])));
            match (group.source, own) {
                (Some(Source::System(node)), Some(own)) if own == (direction.index(), speed) => {
                    if !posters.contains(&node) {
                        posters.push(node);
                    }
                }
                _ => forwards = false,
            }
            speed_from_emergency &= at(Field::Emergency).is_some_and(|e| speed == Some(values[e]));
        }
    }
    let mut fields = Vec::new();
    if any {
        let direction_field = if avoid { Field::Way } else { Field::Direction };
        fields.push((direction_field, values_of(direction_field, directions)));
        if !avoid {
            fields.push((Field::Speed, values_of(Field::Speed, speeds)));
        }
    }
    Posting {
        fields,
        direction_from: any
            .then(|| from.iter().find(|(_, holds)| *holds).map(|&(f, _)| f))
            .flatten(),
        forwards: (any && forwards).then_some(posters),
        speed_from_emergency: any && speed_from_emergency && speeds.count_ones() > 1,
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
    /// The copies' places in the rule base, from 0: the strongest copy's
    /// (the one that bids, and wins) first, then the others in order.
    indices: Vec<usize>,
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
    let mut copies: BTreeMap<String, (Vec<usize>, &Classifier<f32>)> = BTreeMap::new();
    for (index, rule) in system.rules.iter().enumerate() {
        let (indices, strongest) = copies
            .entry(pattern(rule, shape))
            .or_insert((Vec::new(), rule));
        if rule.strength > strongest.strength {
            *strongest = rule;
            indices.insert(0, index);
        } else {
            indices.push(index);
        }
    }
    let mut rules: Vec<Merged> = copies
        .into_iter()
        .map(|(pattern, (indices, rule))| Merged {
            pattern,
            count: indices.len(),
            indices,
            strength: rule.strength,
            specificity: rule.specificity(shape),
            conditions: rule.conditions[..shape.conditions() as usize]
                .iter()
                .map(|&c| read(c.with_len(shape.condition_bits()), &vocabulary))
                .collect(),
            action: posting(rule, shape, system.view, &vocabulary),
        })
        .collect();
    rules.sort_by(|a, b| b.strength.total_cmp(&a.strength));
    rules
}

/// The rule bases as text: `title`, a legend (how `AVOID`'s and `FINAL`'s
/// directions read under the hierarchy's `wiring`), then per system one line
/// per distinct rule, strongest first. No line starts with `#`, so a
/// condition such as `##01` never reads as a heading.
pub fn text(title: &str, wiring: Option<Wiring>, systems: &[SystemRules]) -> String {
    let mut out = format!("{title}\n");
    out.push_str(
        "index: the rule's place in its rule base, from 0 (the strongest copy's first, as\n\
         replay's page names a winner); count: copies of the rule, merged; strength: the\n\
         strongest copy's (the one that bids); specific: share of condition positions that\n\
         are not #; any: condition fields that take every value\n(2/2: every message)",
    );
    out.push_str(match wiring {
        Some(Wiring::Engineered) => {
            "; AVOID's and FINAL's directions are relative\nto the intended move\n"
        }
        Some(Wiring::Raw) => "; every direction is the world's (N, NE, ...)\n",
        None => "\n",
    });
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
        let places: Vec<String> = rules.iter().map(|r| places(&r.indices)).collect();
        let at = places.iter().map(String::len).max().unwrap_or(0).max(5);
        let _ = writeln!(
            out,
            "{:>at$} {:>7} {:>10} {:>8} {:>5}  {:<width$}  meaning",
            "index", "count", "strength", "specific", "any", "rule"
        );
        for (rule, place) in rules.iter().zip(&places) {
            let (any, all) = rule.generality();
            let _ = writeln!(
                out,
                "{place:>at$} {:>7} {:>10.3} {:>8.2} {:>5}  {:<width$}  {}",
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

/// A rule's places in its rule base as `show` lists them: the first four,
/// then how many more (`3,17,22,40,+5`).
fn places(indices: &[usize]) -> String {
    let mut shown: Vec<String> = indices.iter().take(4).map(usize::to_string).collect();
    if indices.len() > 4 {
        shown.push(format!("+{}", indices.len() - 4));
    }
    shown.join(",")
}

/// Each rule of `system`'s rule base, by its place, as `show` prints it:
/// the rule as the paper writes it and what it means.
pub fn rule_words(system: &SystemRules) -> Vec<String> {
    let mut words = vec![String::new(); system.rules.len()];
    for rule in merged(system) {
        let text = format!("{}  {}", rule.pattern, rule.meaning());
        for &index in &rule.indices {
            words[index].clone_from(&text);
        }
    }
    words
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
                        "indices": rule.indices,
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
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed, Wiring::Engineered).unwrap()
            [Node::Chase];
        system(
            View::Node(Node::Chase, Inputs::Needed, Wiring::Engineered),
            shape,
            rules,
        )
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
        // Each rule's places in the rule base, the copy that bids first.
        assert_eq!(rules[0].indices, [2, 0]);
        assert_eq!(rules[1].indices, [1]);
    }

    #[test]
    fn a_rule_is_found_by_its_place_in_the_rule_base_as_show_lists_it() {
        let base = chase(&[
            ("0100 : 0100", 5.0),
            ("#### : ####", 7.0),
            ("0100 : 0100", 9.0),
        ]);
        let words = rule_words(&base);
        assert_eq!(words.len(), 3);
        assert!(words[0].starts_with("0100 : 0100  if object "), "{words:?}");
        assert_eq!(words[2], words[0]);
        assert!(words[1].starts_with("#### : ####  if "));
        let shown = text("t", None, &[base]);
        let row = |pattern: &str| {
            shown
                .lines()
                .find(|l| l.contains(pattern))
                .unwrap()
                .to_string()
        };
        assert!(
            row("0100 : 0100").trim_start().starts_with("2,0 "),
            "{shown}"
        );
        assert!(row("#### : ####").trim_start().starts_with("1 "), "{shown}");
        assert_eq!(places(&[9, 1, 2, 3, 4, 5]), "9,1,2,3,+2");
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
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed, Wiring::Engineered).unwrap()
            [Node::Avoid];
        let avoid = system(
            View::Node(Node::Avoid, Inputs::Needed, Wiring::Engineered),
            shape,
            &[("10###### : 010", 1.0)],
        );
        assert_eq!(
            merged(&avoid)[0].meaning(),
            "if blocked ahead, free ahead right then go right of the intended move"
        );
    }

    #[test]
    fn raw_avoid_reads_the_ring_and_selects_move_in_world_directions() {
        let shape =
            lcs_nostd::robot::wiring::shapes(Inputs::Needed, Wiring::Raw).unwrap()[Node::Avoid];
        let view = View::Node(Node::Avoid, Inputs::Needed, Wiring::Raw);
        // SELECT's move (tag 100) north at speed 1, the ring (tag 000)
        // north blocked and north-east free: post east at speed 1.
        let avoid = system(view, shape, &[("00000000100 & 10######000 : 0100", 1.0)]);
        assert_eq!(
            merged(&avoid)[0].meaning(),
            "if SELECT's move direction N, speed 1 and detectors blocked N, free NE \
             then direction E, speed 1"
        );
        // Forwarding SELECT's move when north is free.
        let forward = system(view, shape, &[("####0000100 & 0#######000 : ####", 1.0)]);
        assert_eq!(
            merged(&forward)[0].meaning(),
            "if SELECT's move any and detectors free N then forward SELECT's move"
        );
    }

    #[test]
    fn raw_final_reads_the_ring_in_world_directions() {
        let shape =
            lcs_nostd::robot::wiring::shapes(Inputs::Needed, Wiring::Raw).unwrap()[Node::Final];
        let view = View::Node(Node::Final, Inputs::Needed, Wiring::Raw);
        // AVOID's move (tag 011) east, and east blocked on the ring.
        let last = system(view, shape, &[("010#0000011 & ##1#####000 : ####", 1.0)]);
        assert_eq!(
            merged(&last)[0].meaning(),
            "if AVOID's move direction E, speed any and detectors blocked E \
             then forward AVOID's move"
        );
    }

    #[test]
    fn coordinators_name_the_poster_of_what_they_forward() {
        let shape = lcs_nostd::robot::wiring::shapes(Inputs::Needed, Wiring::Engineered).unwrap()
            [Node::Select];
        let select = system(
            View::Node(Node::Select, Inputs::Needed, Wiring::Engineered),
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
        let text = text(
            "title",
            Some(Wiring::Raw),
            &[chase(&[("##0# : ####", 1.0)])],
        );
        assert!(text.lines().all(|line| !line.starts_with('#')), "{text}");
        assert!(text.contains("##0# : ####"));
        // The legend says how AVOID's and FINAL's directions read.
        assert!(text.contains("every direction is the world's"), "{text}");
        let engineered = super::text("title", Some(Wiring::Engineered), &[]);
        assert!(
            engineered.contains("relative\nto the intended move"),
            "{engineered}"
        );
        let json = json(&[chase(&[("##0# : ####", 1.0)])]);
        assert_eq!(json["TEST"]["rules"][0]["count"], 1);
        assert_eq!(
            json["TEST"]["rules"][0]["conditions"][0][0]["fields"]["emergency"],
            "any"
        );
    }
}
