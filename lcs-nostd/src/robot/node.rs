//! The hierarchy's systems by name, and the two types that hold something
//! per system: a [`NodeMap`] (a value for every node) and a [`NodeSet`]
//! (some of the nodes). Every per-node figure of the crate, the protocol and
//! the host goes through them, so no code indexes by a node's number.
//!
//! ```
//! use lcs_nostd::robot::{Node, NodeMap, NodeSet};
//!
//! let mut rewards = NodeMap::splat(0.0_f32);
//! rewards[Node::Final] = 100.0;
//! let paid: NodeSet = rewards.iter().filter(|(_, &r)| r > 0.0).map(|(node, _)| node).collect();
//! assert_eq!(paid, NodeSet::of(&[Node::Final]));
//! assert_eq!(rewards.map(|r| r / 2.0)[Node::Final], 50.0);
//! ```

use core::ops::{Index, IndexMut};

/// The systems of the hierarchy, in the order of every [`NodeMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Node {
    /// Level 1: chasing and approaching the object (direction and speed).
    Chase = 0,
    /// Level 1: escaping to the lair.
    Escape = 1,
    /// Level 1: the way around an obstacle ahead of the intended move.
    Avoid = 2,
    /// Level 2: forwards the goal behaviour's proposal as the intended move.
    Select = 3,
    /// Level 3: forwards the intended move or the way around it to the effectors.
    Final = 4,
}

/// Number of systems in the hierarchy.
pub const NODES: usize = 5;

impl Node {
    /// Every node, in map order.
    pub const ALL: [Node; NODES] = [
        Node::Chase,
        Node::Escape,
        Node::Avoid,
        Node::Select,
        Node::Final,
    ];

    /// The node's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Node::Chase => "CHASE",
            Node::Escape => "ESCAPE",
            Node::Avoid => "AVOID",
            Node::Select => "SELECT",
            Node::Final => "FINAL",
        }
    }

    /// The node numbered `index` (its place in [`Node::ALL`]): how the wire
    /// and the rule store name a node.
    pub fn from_index(index: usize) -> Option<Node> {
        Self::ALL.get(index).copied()
    }

    /// The node's level in the paper's figure: the basic behaviours 1, the
    /// coordinator `SELECT` 2, `FINAL` 3.
    pub const fn level(self) -> u8 {
        match self {
            Node::Chase | Node::Escape | Node::Avoid => 1,
            Node::Select => 2,
            Node::Final => 3,
        }
    }

    /// The node's number, the inverse of [`Node::from_index`].
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// A value for every node. On the wire and in rules files it is the five
/// values in node order (the bytes of `[T; 5]`), and a defmt log prints it
/// as that array.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct NodeMap<T>([T; NODES]);

#[cfg(feature = "defmt")]
impl<T: defmt::Format> defmt::Format for NodeMap<T> {
    fn format(&self, f: defmt::Formatter) {
        defmt::write!(f, "{}", self.0)
    }
}

impl<T> NodeMap<T> {
    /// The map of `values`, given in node order.
    pub const fn new(values: [T; NODES]) -> Self {
        Self(values)
    }

    /// The map whose value at each node is `value(node)`, called in node order.
    pub fn from_fn(mut value: impl FnMut(Node) -> T) -> Self {
        Self(Node::ALL.map(&mut value))
    }

    /// The values in node order.
    pub const fn values(&self) -> &[T; NODES] {
        &self.0
    }

    /// The values in node order, taken out of the map.
    pub fn into_values(self) -> [T; NODES] {
        self.0
    }

    /// Every node with its value, in node order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = (Node, &T)> + ExactSizeIterator {
        Node::ALL.into_iter().zip(&self.0)
    }

    /// Every node with its value to change, in node order.
    pub fn iter_mut(
        &mut self,
    ) -> impl DoubleEndedIterator<Item = (Node, &mut T)> + ExactSizeIterator {
        Node::ALL.into_iter().zip(&mut self.0)
    }

    /// A map of what `f` makes of each value, called in node order.
    pub fn map<U>(self, f: impl FnMut(T) -> U) -> NodeMap<U> {
        NodeMap(self.0.map(f))
    }

    /// The map of references to the values.
    pub fn each_ref(&self) -> NodeMap<&T> {
        NodeMap(self.0.each_ref())
    }
}

impl<T: Copy> NodeMap<T> {
    /// The same value at every node.
    pub const fn splat(value: T) -> Self {
        Self([value; NODES])
    }
}

impl<T: Copy> NodeMap<Option<T>> {
    /// The nodes that have a value, with it, in node order.
    ///
    /// ```
    /// use lcs_nostd::robot::{Node, NodeMap};
    ///
    /// let some = NodeMap::from_fn(|node| (node == Node::Avoid).then_some(0.8));
    /// assert_eq!(some.present().collect::<Vec<_>>(), [(Node::Avoid, 0.8)]);
    /// ```
    pub fn present(&self) -> impl Iterator<Item = (Node, T)> + '_ {
        self.iter()
            .filter_map(|(node, value)| value.map(|v| (node, v)))
    }
}

impl<T> Index<Node> for NodeMap<T> {
    type Output = T;

    fn index(&self, node: Node) -> &T {
        &self.0[node.index()]
    }
}

impl<T> IndexMut<Node> for NodeMap<T> {
    fn index_mut(&mut self, node: Node) -> &mut T {
        &mut self.0[node.index()]
    }
}

/// Some of the nodes: which learn on a cycle, which learned. On the wire,
/// one byte: bit `i` for the node numbered `i`; a byte with any other bit
/// set is refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NodeSet(u8);

impl NodeSet {
    /// No node.
    pub const EMPTY: NodeSet = NodeSet(0);
    /// Every node.
    pub const ALL: NodeSet = NodeSet((1 << NODES) - 1);

    /// The set of `nodes`.
    pub const fn of(nodes: &[Node]) -> Self {
        let mut set = Self::EMPTY;
        let mut i = 0;
        while i < nodes.len() {
            set = set.with(nodes[i]);
            i += 1;
        }
        set
    }

    /// This set and `node`.
    pub const fn with(self, node: Node) -> Self {
        Self(self.0 | 1 << node.index())
    }

    /// Whether `node` is in the set.
    pub const fn contains(self, node: Node) -> bool {
        self.0 & 1 << node.index() != 0
    }

    /// This set without `node`.
    pub const fn without(self, node: Node) -> Self {
        Self(self.0 & !(1 << node.index()))
    }

    /// Adds `node`.
    pub fn insert(&mut self, node: Node) {
        *self = self.with(node);
    }

    /// Takes `node` out.
    pub fn remove(&mut self, node: Node) {
        *self = self.without(node);
    }

    /// Whether the set holds no node.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The nodes of the set, in node order.
    pub fn iter(self) -> impl DoubleEndedIterator<Item = Node> {
        Node::ALL
            .into_iter()
            .filter(move |&node| self.contains(node))
    }

    /// The set as a map of flags.
    pub fn flags(self) -> NodeMap<bool> {
        NodeMap::from_fn(|node| self.contains(node))
    }

    /// The set's byte: bit `i` for the node numbered `i`.
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// The set of a byte; `None` when a bit names no node.
    pub const fn from_bits(bits: u8) -> Option<Self> {
        if bits & !Self::ALL.0 == 0 {
            Some(Self(bits))
        } else {
            None
        }
    }
}

impl FromIterator<Node> for NodeSet {
    fn from_iter<I: IntoIterator<Item = Node>>(nodes: I) -> Self {
        nodes.into_iter().fold(Self::EMPTY, Self::with)
    }
}

impl serde::Serialize for NodeSet {
    fn serialize<Z: serde::Serializer>(&self, serializer: Z) -> Result<Z::Ok, Z::Error> {
        serializer.serialize_u8(self.0)
    }
}

impl<'de> serde::Deserialize<'de> for NodeSet {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let bits = u8::deserialize(deserializer)?;
        Self::from_bits(bits).ok_or_else(|| {
            serde::de::Error::invalid_value(
                serde::de::Unexpected::Unsigned(bits.into()),
                &"a set of the five nodes (bits 0-4)",
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_node_has_its_index_and_its_place_in_a_map() {
        for (i, node) in Node::ALL.into_iter().enumerate() {
            assert_eq!(node.index(), i);
            assert_eq!(Node::from_index(i), Some(node));
            let map = NodeMap::from_fn(|n| n == node);
            assert_eq!(map.values().iter().position(|&b| b), Some(i));
            assert!(map[node]);
        }
        assert_eq!(Node::from_index(NODES), None);
    }

    #[test]
    fn a_map_is_the_bytes_of_its_array() {
        let map = NodeMap::new([1u16, 2, 300, 4, 5]);
        assert_eq!(
            postcard::to_allocvec(&map).unwrap(),
            postcard::to_allocvec(map.values()).unwrap()
        );
        let back: NodeMap<u16> =
            postcard::from_bytes(&postcard::to_allocvec(&map).unwrap()).unwrap();
        assert_eq!(back, map);
    }

    #[test]
    fn a_set_is_one_byte_and_refuses_bits_that_name_no_node() {
        let set = NodeSet::of(&[Node::Chase, Node::Final]);
        assert_eq!(postcard::to_allocvec(&set).unwrap(), [0b1_0001]);
        assert_eq!(postcard::from_bytes::<NodeSet>(&[0b1_0001]), Ok(set));
        assert!(postcard::from_bytes::<NodeSet>(&[0b10_0000]).is_err());
        assert_eq!(set.iter().collect::<Vec<_>>(), [Node::Chase, Node::Final]);
        assert_eq!(NodeSet::ALL.iter().count(), NODES);
        assert!(NodeSet::EMPTY.is_empty() && !set.is_empty());
        let mut less = set;
        less.remove(Node::Chase);
        assert_eq!(less, NodeSet::of(&[Node::Final]));
        less.insert(Node::Chase);
        assert_eq!(less, set);
        assert_eq!(set.flags().values(), &[true, false, false, false, true]);
    }

    proptest::proptest! {
        #[test]
        fn a_set_holds_what_was_put_in_it(bits in 0u8..32) {
            let nodes: Vec<Node> = Node::ALL.into_iter().filter(|n| bits & 1 << n.index() != 0).collect();
            let set = NodeSet::of(&nodes);
            proptest::prop_assert_eq!(set.bits(), bits);
            proptest::prop_assert_eq!(set.iter().collect::<Vec<_>>(), nodes.clone());
            proptest::prop_assert_eq!(nodes.into_iter().collect::<NodeSet>(), set);
        }
    }
}
