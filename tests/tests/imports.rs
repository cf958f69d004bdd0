//! No import circles: in `lcs-nostd`, `host-sim` (library and binary),
//! `target-link` and `xtask`, no file reaches itself through the files it imports from.
//!
//! The files are parsed with `syn`. An edge goes from a file to the file
//! that defines what it names: every `use` and every `crate::`, `super::`
//! or `self::` path in its code (test modules left out), followed through
//! re-exports (`pub use`) to the defining file, so that a module that
//! gathers its children's names does not tie them into a circle. Circles
//! are the strongly connected components of more than one file.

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

/// `path` (as written in module `at`) made absolute, or `None` for a path
/// into another crate.
fn absolute(at: &[String], path: &[String]) -> Option<Vec<String>> {
    let (first, rest) = path.split_first()?;
    let mut base: Vec<String> = match first.as_str() {
        "crate" => Vec::new(),
        "self" => at.to_vec(),
        "super" => at[..at.len().checked_sub(1)?].to_vec(),
        _ => return None,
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

/// Collects the paths of code: every `crate::`, `super::`, `self::` path.
struct Paths<'a> {
    at: &'a [String],
    out: Vec<Vec<String>>,
}

impl<'ast> Visit<'ast> for Paths<'_> {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        if let Some(absolute) = absolute(self.at, &segments) {
            self.out.push(absolute);
        }
        syn::visit::visit_path(self, path);
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        // Macro arguments are tokens to syn: `write!(f, "{}", crate::x::Y)`.
        macro_paths(mac.tokens.clone(), self.at, &mut self.out);
        syn::visit::visit_macro(self, mac);
    }

    fn visit_item_mod(&mut self, module: &'ast syn::ItemMod) {
        if !is_test(&module.attrs) {
            syn::visit::visit_item_mod(self, module);
        }
    }

    fn visit_item_use(&mut self, _: &'ast syn::ItemUse) {
        // Read with their bindings in `read_module`.
    }
}

/// The `crate::`, `super::` and `self::` paths among `tokens`.
fn macro_paths(tokens: proc_macro2::TokenStream, at: &[String], out: &mut Vec<Vec<String>>) {
    use proc_macro2::TokenTree;
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut i = 0;
    while i < tokens.len() {
        match &tokens[i] {
            TokenTree::Group(group) => macro_paths(group.stream(), at, out),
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
                if let Some(path) = absolute(at, &segments).filter(|_| segments.len() > 1) {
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
        names: Vec::new(),
    };
    // Children live in `dir/`: beside lib.rs, main.rs and mod.rs, in `name/` otherwise.
    let dir = match file.file_stem().and_then(|s| s.to_str()) {
        Some("lib" | "main" | "mod") => file.parent().unwrap().to_owned(),
        _ => file.with_extension(""),
    };
    let mut children = Vec::new();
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
                let mut bound = Vec::new();
                use_paths(&u.tree, &mut Vec::new(), &mut bound);
                let public = !matches!(u.vis, syn::Visibility::Inherited);
                for (name, target) in bound {
                    let Some(target) = absolute(&path, &target) else {
                        continue;
                    };
                    if public {
                        module.exports.insert(name, target.clone());
                    }
                    module.names.push(target);
                }
            }
            _ => {}
        }
    }
    let mut paths = Paths {
        at: &path,
        out: Vec::new(),
    };
    for item in &syntax.items {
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

impl Crate {
    fn read(root: &Path) -> Self {
        let mut krate = Crate {
            modules: BTreeMap::new(),
        };
        read_module(&mut krate, Vec::new(), root);
        krate
    }

    /// The file that defines what `path` names, following re-exports.
    fn defining_file(&self, path: &[String], depth: usize) -> Option<&Path> {
        let split = (0..=path.len())
            .rev()
            .find(|&n| self.modules.contains_key(&path[..n]))?;
        let module = &self.modules[&path[..split]];
        let Some(name) = path.get(split) else {
            return Some(&module.file);
        };
        if module.defines.contains(name) || depth == 0 {
            return Some(&module.file);
        }
        match module.exports.get(name).or_else(|| module.exports.get("*")) {
            Some(target) => {
                let mut target = target.clone();
                if module.exports.contains_key(name) {
                    target.extend(path[split + 1..].iter().cloned());
                } else {
                    target.extend(path[split..].iter().cloned());
                }
                self.defining_file(&target, depth - 1)
                    .or(Some(&module.file))
            }
            None => Some(&module.file),
        }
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
        "xtask/src/main.rs",
    ];
    let found: Vec<String> = roots
        .iter()
        .flat_map(|root| circles_of(&repository().join(root)))
        .collect();
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn a_circle_is_found_and_a_gathering_module_is_not_one() {
    let dir = std::env::temp_dir().join(format!("imports-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src/shapes")).unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.join("src").join(name), text).unwrap();
    // `shapes` gathers its children's names; `square` uses `circle`'s
    // through it: no circle.
    write("lib.rs", "pub mod shapes;\nmod a;\nmod b;\n");
    write(
        "shapes/mod.rs",
        "mod circle;\nmod square;\npub use circle::Circle;\npub use square::Square;\n",
    );
    write("shapes/circle.rs", "pub struct Circle;\n");
    write(
        "shapes/square.rs",
        "use super::Circle;\npub struct Square(Circle);\n#[cfg(test)]\nmod tests { use crate::a::A; }\n",
    );
    // `a` and `b` import each other, one through a path in code.
    write("a.rs", "use crate::b::B;\npub struct A;\n");
    write(
        "b.rs",
        "pub struct B;\nfn f() { let _ = format!(\"{:?}\", crate::a::A); }\n",
    );
    let found = circles_of(&dir.join("src/lib.rs"));
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("a.rs -> ") && found[0].contains("b.rs -> "),
        "{found:?}"
    );
}
