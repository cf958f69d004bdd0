//! No import circles: in `lcs-nostd`, `host-sim` (library and binary),
//! `target-link`, `firmware-runner` and `xtask`, no file reaches itself
//! through the files it imports from.
//!
//! The files are parsed with `syn`. An edge goes from a file to the file
//! that defines what it names: every `use` and every path of two or more
//! segments in its code (test modules left out) that starts with `crate`,
//! `super`, `self` or a name the module defines or imports (Rust 2018
//! paths are relative: `use probes::*` in `compare/mod.rs` names
//! `compare::probes`), followed through re-exports (`pub use`) to the
//! defining file, so that a module that gathers its children's names does
//! not tie them into a circle. Visibilities (`pub(super)`) name no import.
//! Circles are the strongly connected components of more than one file.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use syn::visit::Visit;

/// A module: its file and what the file says.
struct Module {
    file: PathBuf,
    /// Names the file defines (items, and its child modules).
    defines: BTreeSet<String>,
    /// `pub use` re-exports: name -> the absolute path it stands for.
    exports: HashMap<String, Vec<String>>,
    /// `pub use x::*` re-exports: the absolute paths of the `x`s.
    globs: Vec<Vec<String>>,
    /// Everything its code names, as absolute paths.
    names: Vec<Vec<String>>,
}

/// A crate's modules, by absolute path (`[]` is the crate root).
struct Crate {
    modules: BTreeMap<Vec<String>, Module>,
}

/// Whether `attrs` hold `#[cfg(test)]` or `#[cfg(all(..., test, ...))]`.
fn is_test(attrs: &[syn::Attribute]) -> bool {
    fn test_only(meta: &syn::Meta) -> bool {
        match meta {
            syn::Meta::Path(path) => path.is_ident("test"),
            syn::Meta::List(list) if list.path.is_ident("all") => list
                .parse_args_with(
                    syn::punctuated::Punctuated::<syn::Meta, syn::Token![,]>::parse_terminated,
                )
                .is_ok_and(|all| all.iter().any(test_only)),
            _ => false,
        }
    }
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && a.parse_args::<syn::Meta>().is_ok_and(|m| test_only(&m))
    })
}

/// The paths a `use` tree names, `prefix` first; `rename` gets the name
/// each binds.
fn use_paths(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<(String, Vec<String>)>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            use_paths(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let mut path = prefix.clone();
            let name = n.ident.to_string();
            if name != "self" {
                path.push(name.clone());
            }
            let bound = if name == "self" {
                prefix.last().cloned().unwrap_or_default()
            } else {
                name
            };
            out.push((bound, path));
        }
        syn::UseTree::Rename(r) => {
            let mut path = prefix.clone();
            path.push(r.ident.to_string());
            out.push((r.rename.to_string(), path));
        }
        syn::UseTree::Glob(_) => out.push(("*".into(), prefix.clone())),
        syn::UseTree::Group(g) => {
            for tree in &g.items {
                use_paths(tree, prefix, out);
            }
        }
    }
}

/// The names a relative path can start with in a module, each with the
/// absolute path it stands for: what the module defines and imports.
type Scope = HashMap<String, Vec<String>>;

/// `path` (as written in module `at`, whose names are `scope`) made
/// absolute, or `None` for a path into another crate.
fn absolute(at: &[String], scope: &Scope, path: &[String]) -> Option<Vec<String>> {
    let (first, rest) = path.split_first()?;
    let mut base: Vec<String> = match first.as_str() {
        "crate" => Vec::new(),
        "self" => at.to_vec(),
        "super" => at[..at.len().checked_sub(1)?].to_vec(),
        name => scope.get(name)?.clone(),
    };
    let mut rest = rest;
    while let Some((next, tail)) = rest.split_first() {
        if next != "super" {
            break;
        }
        base.pop();
        rest = tail;
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// Collects the paths of code (a module's own `use` items are read with
/// their bindings in `read_module`).
struct Paths<'a> {
    at: &'a [String],
    scope: &'a Scope,
    out: Vec<Vec<String>>,
}

impl<'ast> Visit<'ast> for Paths<'_> {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        // One segment is a local, or a name whose `use` already counts.
        if let Some(absolute) =
            absolute(self.at, self.scope, &segments).filter(|_| segments.len() > 1)
        {
            self.out.push(absolute);
        }
        syn::visit::visit_path(self, path);
    }

    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {
        // `pub(super)` and `pub(in crate::x)` restrict, they import nothing.
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        // Macro arguments are tokens to syn: `write!(f, "{}", crate::x::Y)`.
        macro_paths(mac.tokens.clone(), self.at, self.scope, &mut self.out);
        syn::visit::visit_macro(self, mac);
    }

    fn visit_item_mod(&mut self, module: &'ast syn::ItemMod) {
        if !is_test(&module.attrs) {
            syn::visit::visit_item_mod(self, module);
        }
    }

    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        // A `use` in a function or an inline module binds nothing the
        // module's other paths see, but still imports.
        if !is_test(&item.attrs) {
            let mut bound = Vec::new();
            use_paths(&item.tree, &mut Vec::new(), &mut bound);
            let targets = bound
                .iter()
                .filter_map(|(_, t)| absolute(self.at, self.scope, t));
            self.out.extend(targets);
        }
    }
}

/// The paths of two or more segments among `tokens` that `absolute` makes absolute.
fn macro_paths(
    tokens: proc_macro2::TokenStream,
    at: &[String],
    scope: &Scope,
    out: &mut Vec<Vec<String>>,
) {
    use proc_macro2::TokenTree;
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut i = 0;
    while i < tokens.len() {
        match &tokens[i] {
            TokenTree::Group(group) => macro_paths(group.stream(), at, scope, out),
            TokenTree::Ident(first) => {
                // An identifier, then `::` and an identifier, as often as they come.
                let mut segments = vec![first.to_string()];
                while let (
                    Some(TokenTree::Punct(a)),
                    Some(TokenTree::Punct(b)),
                    Some(TokenTree::Ident(next)),
                ) = (tokens.get(i + 1), tokens.get(i + 2), tokens.get(i + 3))
                {
                    if a.as_char() != ':' || b.as_char() != ':' {
                        break;
                    }
                    segments.push(next.to_string());
                    i += 3;
                }
                if let Some(path) = absolute(at, scope, &segments).filter(|_| segments.len() > 1) {
                    out.push(path);
                }
            }
            _ => {}
        }
        i += 1;
    }
}

/// Reads the module at `path` from `file`, and its children's files.
fn read_module(krate: &mut Crate, path: Vec<String>, file: &Path) {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let syntax = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let mut module = Module {
        file: file.to_owned(),
        defines: BTreeSet::new(),
        exports: HashMap::new(),
        globs: Vec::new(),
        names: Vec::new(),
    };
    // Children live in `dir/`: beside lib.rs, main.rs and mod.rs, in `name/` otherwise.
    let dir = match file.file_stem().and_then(|s| s.to_str()) {
        Some("lib" | "main" | "mod") => file.parent().unwrap().to_owned(),
        _ => file.with_extension(""),
    };
    let mut children = Vec::new();
    let mut uses = Vec::new();
    for item in &syntax.items {
        let name = match item {
            syn::Item::Const(i) => Some(&i.ident),
            syn::Item::Enum(i) => Some(&i.ident),
            syn::Item::Fn(i) => Some(&i.sig.ident),
            syn::Item::Static(i) => Some(&i.ident),
            syn::Item::Struct(i) => Some(&i.ident),
            syn::Item::Trait(i) => Some(&i.ident),
            syn::Item::Type(i) => Some(&i.ident),
            syn::Item::Union(i) => Some(&i.ident),
            syn::Item::Macro(i) => i.ident.as_ref(),
            _ => None,
        };
        if let Some(name) = name {
            module.defines.insert(name.to_string());
        }
        match item {
            syn::Item::Mod(m) if is_test(&m.attrs) => {}
            syn::Item::Mod(m) => {
                module.defines.insert(m.ident.to_string());
                if m.content.is_none() {
                    children.push(m.ident.to_string());
                }
            }
            syn::Item::Use(u) if !is_test(&u.attrs) => {
                let public = !matches!(u.vis, syn::Visibility::Inherited);
                let mut bound = Vec::new();
                use_paths(&u.tree, &mut Vec::new(), &mut bound);
                uses.extend(
                    bound
                        .into_iter()
                        .map(|(name, target)| (name, target, public)),
                );
            }
            _ => {}
        }
    }
    let mut scope: Scope = module
        .defines
        .iter()
        .map(|name| {
            let mut absolute = path.clone();
            absolute.push(name.clone());
            (name.clone(), absolute)
        })
        .collect();
    // A `use` may start from a name another `use` binds, in any order:
    // bind until no more resolve; the rest lead into other crates.
    loop {
        let before = uses.len();
        uses.retain(|(name, target, public)| {
            let Some(target) = absolute(&path, &scope, target) else {
                return true;
            };
            match (name.as_str(), public) {
                ("*", true) => module.globs.push(target.clone()),
                ("*", false) => {}
                (_, true) => {
                    module.exports.insert(name.clone(), target.clone());
                    scope.insert(name.clone(), target.clone());
                }
                (_, false) => {
                    scope.insert(name.clone(), target.clone());
                }
            }
            module.names.push(target);
            false
        });
        if uses.len() == before {
            break;
        }
    }
    let mut paths = Paths {
        at: &path,
        scope: &scope,
        out: Vec::new(),
    };
    for item in syntax
        .items
        .iter()
        .filter(|i| !matches!(i, syn::Item::Use(_)))
    {
        paths.visit_item(item);
    }
    module.names.extend(paths.out);
    krate.modules.insert(path.clone(), module);
    for child in children {
        let flat = dir.join(format!("{child}.rs"));
        let nested = dir.join(&child).join("mod.rs");
        let file = if flat.exists() { flat } else { nested };
        let mut child_path = path.clone();
        child_path.push(child);
        read_module(krate, child_path, &file);
    }
}

/// `target`, then `rest`.
fn joined(target: &[String], rest: &[String]) -> Vec<String> {
    target.iter().chain(rest).cloned().collect()
}

impl Crate {
    fn read(root: &Path) -> Self {
        let mut krate = Crate {
            modules: BTreeMap::new(),
        };
        read_module(&mut krate, Vec::new(), root);
        krate
    }

    /// The innermost module `path` leads into, after how many segments.
    fn module_of(&self, path: &[String]) -> Option<(usize, &Module)> {
        (0..=path.len())
            .rev()
            .find_map(|n| Some((n, self.modules.get(&path[..n])?)))
    }

    /// The file that defines what `path` names, following re-exports.
    fn defining_file(&self, path: &[String], depth: usize) -> Option<&Path> {
        let (split, module) = self.module_of(path)?;
        let Some(name) = path.get(split) else {
            return Some(&module.file);
        };
        if module.defines.contains(name) || depth == 0 {
            return Some(&module.file);
        }
        // Of several globs, the one that has the name.
        let target = match module.exports.get(name) {
            Some(target) => Some(joined(target, &path[split + 1..])),
            None => module
                .globs
                .iter()
                .map(|glob| joined(glob, &path[split..]))
                .find(|target| self.has(target, depth - 1)),
        };
        target
            .and_then(|target| self.defining_file(&target, depth - 1))
            .or(Some(&module.file))
    }

    /// Whether `path` names a module, or an item that a module defines or
    /// re-exports.
    fn has(&self, path: &[String], depth: usize) -> bool {
        let Some((split, module)) = self.module_of(path) else {
            return false;
        };
        let Some(name) = path.get(split) else {
            return true;
        };
        module.defines.contains(name)
            || module.exports.contains_key(name)
            || depth > 0
                && module
                    .globs
                    .iter()
                    .any(|glob| self.has(&joined(glob, &path[split..]), depth - 1))
    }

    /// File -> the files it imports from.
    fn edges(&self) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
        let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
        for module in self.modules.values() {
            let from = edges.entry(module.file.clone()).or_default();
            for name in &module.names {
                if let Some(to) = self.defining_file(name, 8) {
                    if to != module.file {
                        from.insert(to.to_owned());
                    }
                }
            }
        }
        edges
    }
}

/// The strongly connected components of more than one file (Tarjan).
fn circles(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Vec<Vec<PathBuf>> {
    struct State<'a> {
        edges: &'a BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        index: HashMap<&'a Path, usize>,
        low: HashMap<&'a Path, usize>,
        stack: Vec<&'a Path>,
        on_stack: BTreeSet<&'a Path>,
        found: Vec<Vec<PathBuf>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a Path) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.edges.get(v).into_iter().flatten() {
            let w = w.as_path();
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[w].min(s.low[v]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.index[w].min(s.low[v]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.to_owned());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.found.push(component);
            }
        }
    }
    let mut state = State {
        edges,
        index: HashMap::new(),
        low: HashMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !state.index.contains_key(v.as_path()) {
            visit(&mut state, v);
        }
    }
    state.found
}

/// The circles of the crate whose root file is `root`, with what ties
/// them: between its files, and between its folders (each folder of `src/`
/// taken with everything in it as one, each file beside them as itself).
fn circles_of(root: &Path) -> Vec<String> {
    let edges = Crate::read(root).edges();
    let src = root.parent().expect("a root file lives in src/");
    let folder = |file: &Path| -> PathBuf {
        let relative = file.strip_prefix(src).unwrap_or(file);
        match relative.components().next() {
            Some(first) if relative.components().count() > 1 => src.join(first),
            _ => file.to_owned(),
        }
    };
    let mut folders: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (from, to) in &edges {
        let targets = folders.entry(folder(from)).or_default();
        targets.extend(to.iter().map(|t| folder(t)).filter(|t| *t != folder(from)));
    }
    [edges, folders]
        .iter()
        .flat_map(|graph| {
            circles(graph).into_iter().map(move |nodes| {
                let ties: Vec<String> = nodes
                    .iter()
                    .flat_map(|from| {
                        graph[from]
                            .iter()
                            .filter(|to| nodes.contains(to))
                            .map(move |to| format!("{} -> {}", from.display(), to.display()))
                    })
                    .collect();
                ties.join("; ")
            })
        })
        // A circle of files beside the folders is a circle of both graphs.
        .collect::<BTreeSet<String>>()
        .into_iter()
        .collect()
}

fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("the repository")
}

#[test]
fn no_crate_imports_in_a_circle() {
    let roots = [
        "lcs-nostd/src/lib.rs",
        "host-sim/src/lib.rs",
        "host-sim/src/main.rs",
        "target-link/src/lib.rs",
        "firmware-runner/src/main.rs",
        "xtask/src/main.rs",
    ];
    let found: Vec<String> = roots
        .iter()
        .flat_map(|root| circles_of(&repository().join(root)))
        .collect();
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

/// The circles of a crate made of `files` (paths under `src/`, `lib.rs`
/// the root), written to a folder of its own under the temporary one.
fn circles_in(name: &str, files: &[(&str, &str)]) -> Vec<String> {
    let dir = std::env::temp_dir().join(format!("imports-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (path, text) in files {
        let file = dir.join("src").join(path);
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(file, text).unwrap();
    }
    let found = circles_of(&dir.join("src/lib.rs"));
    std::fs::remove_dir_all(&dir).unwrap();
    found
}

#[test]
fn a_circle_is_found_and_a_gathering_module_is_not_one() {
    let found = circles_in(
        "gathering",
        &[
            // `shapes` gathers its children's names; `square` uses
            // `circle`'s through it: no circle.
            ("lib.rs", "pub mod shapes;\nmod globs;\nmod a;\nmod b;\n"),
            (
                "shapes/mod.rs",
                "mod circle;\nmod square;\npub use circle::Circle;\npub use square::Square;\n",
            ),
            ("shapes/circle.rs", "pub struct Circle;\n"),
            (
                "shapes/square.rs",
                "use super::Circle;\npub struct Square(Circle);\n#[cfg(test)]\nmod tests { use crate::a::A; }\n",
            ),
            // Of two globs, `super::First` is `first`'s, not `second`'s
            // (which names `user`): no circle.
            (
                "globs/mod.rs",
                "mod first;\nmod second;\nmod user;\npub use first::*;\npub use second::*;\n",
            ),
            ("globs/first.rs", "pub struct First;\n"),
            ("globs/second.rs", "use super::user::U;\npub struct Second(U);\n"),
            ("globs/user.rs", "use super::First;\npub struct U;\n"),
            // `a` and `b` import each other, one through a path in code.
            ("a.rs", "use crate::b::B;\npub struct A;\n"),
            (
                "b.rs",
                "pub struct B;\nfn f() { let _ = format!(\"{:?}\", crate::a::A); }\n",
            ),
        ],
    );
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("a.rs -> ") && found[0].contains("b.rs -> "),
        "{found:?}"
    );
}

#[test]
fn a_path_from_a_child_module_is_an_import() {
    let found = circles_in(
        "relative",
        &[
            ("lib.rs", "mod used;\nmod called;\nmod through;\n"),
            // `use probe::P` names `used::probe`, which uses its parent.
            ("used/mod.rs", "mod probe;\nuse probe::P;\npub struct Y;\n"),
            ("used/probe.rs", "use super::Y;\npub struct P(Y);\n"),
            // `probe::f()` in code, no `use`.
            (
                "called/mod.rs",
                "mod probe;\npub struct Y;\nfn g() { probe::f(); }\n",
            ),
            ("called/probe.rs", "pub fn f() { let _ = super::Y; }\n"),
            // `robot::node::N` through a module that a `use` binds.
            ("through/mod.rs", "mod robot;\nmod user;\n"),
            ("through/robot/mod.rs", "pub mod node;\n"),
            (
                "through/robot/node.rs",
                "use super::super::user::Y;\npub struct N(Y);\n",
            ),
            (
                "through/user.rs",
                "use super::robot;\npub struct Y;\nfn g() { let _ = robot::node::N; }\n",
            ),
        ],
    );
    let found = found.join("\n");
    for tie in [
        "used/mod.rs -> ",
        "used/probe.rs -> ",
        "called/mod.rs -> ",
        "called/probe.rs -> ",
        "through/user.rs -> ",
        "through/robot/node.rs -> ",
    ] {
        assert!(found.contains(tie), "no {tie} in:\n{found}");
    }
}

#[test]
fn a_visibility_is_not_an_import() {
    let found = circles_in(
        "visibility",
        &[
            (
                "lib.rs",
                "mod outer;\nfn g() { self::outer::inner::h(); }\n",
            ),
            ("outer/mod.rs", "pub mod inner;\nuse self::inner::{f, S};\n"),
            (
                "outer/inner.rs",
                "pub(super) fn f() {}\npub(in crate::outer) struct S;\npub(crate) fn h() {}\n",
            ),
        ],
    );
    assert!(found.is_empty(), "{found:?}");
}
