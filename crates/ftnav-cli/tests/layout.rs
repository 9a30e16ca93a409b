//! The workspace's source layout, checked from the sources themselves:
//!
//! - inside every crate the files form a one-way graph: an edge runs from a file to every
//!   file a `crate::…`, `super::…`, `self::…` or child-module path in it names (in `use`
//!   items, re-exports and code); no two files reach each other (declaring a module,
//!   `mod x;`, is containment, not an edge);
//! - no function outside tests is over 100 lines;
//! - no Rust file is over 700 lines;
//! - ARCHITECTURE.md shows the module graph (one line a file) as it is.
//!
//! Test code (`#[cfg(test)]` modules and files, `#[test]` functions) is left out of the
//! first two checks. Paths are resolved to the longest module prefix they name, so an item
//! re-exported by a parent counts as the parent's.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// Longest function allowed outside tests, in lines (signature to closing brace).
const MAX_FN_LINES: usize = 100;
/// Longest Rust file allowed, in lines.
const MAX_FILE_LINES: usize = 700;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// Every crate root to check: `src/lib.rs` and `src/main.rs` of each workspace crate and
/// of the Python extension.
fn crate_roots(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.push(root.join("python"));
    dirs.sort();
    let mut roots = Vec::new();
    for dir in dirs {
        for name in ["src/lib.rs", "src/main.rs"] {
            let file = dir.join(name);
            if file.is_file() {
                roots.push(file);
            }
        }
    }
    roots
}

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        if a.path().is_ident("test") {
            return true;
        }
        let syn::Meta::List(list) = &a.meta else {
            return false;
        };
        // `cfg(test)` and `cfg(all(test, …))`, not `cfg(not(test))`.
        let text = list.tokens.to_string();
        a.path().is_ident("cfg") && text.contains("test") && !text.contains("not")
    })
}

/// One file of a crate's module tree.
struct ModFile {
    path: PathBuf,
    /// The module path of the file (empty for the crate root).
    module: Vec<String>,
    ast: syn::File,
}

/// The module tree of one crate: its files and every module path (inline modules map to
/// their file).
struct Crate {
    files: Vec<ModFile>,
    modules: BTreeMap<Vec<String>, usize>,
}

fn child_file(parent: &Path, is_dir_owner: bool, name: &str) -> PathBuf {
    let dir = if is_dir_owner {
        parent.parent().unwrap().to_path_buf()
    } else {
        parent.with_extension("")
    };
    let flat = dir.join(format!("{name}.rs"));
    if flat.is_file() {
        flat
    } else {
        dir.join(name).join("mod.rs")
    }
}

fn load_crate(root: &Path) -> Crate {
    let mut krate = Crate {
        files: Vec::new(),
        modules: BTreeMap::new(),
    };
    let mut queue = vec![(root.to_path_buf(), Vec::new(), true)];
    while let Some((path, module, dir_owner)) = queue.pop() {
        let text = fs::read_to_string(&path).unwrap();
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let id = krate.files.len();
        let mut inline = Vec::new();
        collect_modules(
            &ast.items,
            &module,
            &path,
            dir_owner,
            &mut inline,
            &mut queue,
        );
        krate.modules.insert(module.clone(), id);
        for m in inline {
            krate.modules.insert(m, id);
        }
        krate.files.push(ModFile { path, module, ast });
    }
    krate
}

fn collect_modules(
    items: &[syn::Item],
    module: &[String],
    path: &Path,
    dir_owner: bool,
    inline: &mut Vec<Vec<String>>,
    queue: &mut Vec<(PathBuf, Vec<String>, bool)>,
) {
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        if is_cfg_test(&m.attrs) {
            continue;
        }
        let mut child = module.to_vec();
        child.push(m.ident.to_string());
        match &m.content {
            Some((_, items)) => {
                inline.push(child.clone());
                collect_modules(items, &child, path, dir_owner, inline, queue);
            }
            None => {
                let file = child_file(path, dir_owner, &m.ident.to_string());
                let owner = file.file_name().unwrap() == "mod.rs";
                queue.push((file, child, owner));
            }
        }
    }
}

/// The paths a file names, each with the module it is named in.
#[derive(Default)]
struct PathCollector {
    module: Vec<String>,
    paths: Vec<(Vec<String>, Vec<String>)>,
    fns: Vec<(String, usize, usize)>,
}

impl PathCollector {
    fn push(&mut self, segments: Vec<String>) {
        self.paths.push((self.module.clone(), segments));
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut full = prefix.clone();
                full.push(n.ident.to_string());
                self.push(full);
            }
            syn::UseTree::Rename(r) => {
                let mut full = prefix.clone();
                full.push(r.ident.to_string());
                self.push(full);
            }
            syn::UseTree::Glob(_) => self.push(prefix.clone()),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    fn function(&mut self, name: &syn::Ident, sig: &syn::Signature, block: &syn::Block) {
        let start = sig.fn_token.span.start().line;
        let end = block.brace_token.span.close().end().line;
        self.fns.push((name.to_string(), start, end + 1 - start));
    }
}

impl<'ast> Visit<'ast> for PathCollector {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs: &[syn::Attribute] = match item {
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Use(u) => &u.attrs,
            syn::Item::Const(c) => &c.attrs,
            syn::Item::Static(s) => &s.attrs,
            syn::Item::Struct(s) => &s.attrs,
            syn::Item::Enum(e) => &e.attrs,
            syn::Item::Trait(t) => &t.attrs,
            syn::Item::Macro(m) => &m.attrs,
            _ => &[],
        };
        if is_cfg_test(attrs) {
            return;
        }
        match item {
            syn::Item::Mod(m) => {
                self.module.push(m.ident.to_string());
                if let Some((_, items)) = &m.content {
                    for i in items {
                        self.visit_item(i);
                    }
                }
                self.module.pop();
            }
            syn::Item::Use(u) => self.use_tree(&mut Vec::new(), &u.tree),
            syn::Item::Fn(f) => {
                self.function(&f.sig.ident, &f.sig, &f.block);
                syn::visit::visit_item_fn(self, f);
            }
            other => syn::visit::visit_item(self, other),
        }
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        if is_cfg_test(&f.attrs) {
            return;
        }
        self.function(&f.sig.ident, &f.sig, &f.block);
        syn::visit::visit_impl_item_fn(self, f);
    }

    fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
        if let Some(block) = &f.default {
            self.function(&f.sig.ident, &f.sig, block);
        }
        syn::visit::visit_trait_item_fn(self, f);
    }

    fn visit_stmt(&mut self, stmt: &'ast syn::Stmt) {
        if let syn::Stmt::Item(item) = stmt {
            self.visit_item(item);
        } else {
            syn::visit::visit_stmt(self, stmt);
        }
    }

    // `pub(super)` and `pub(in …)` name who may see an item, not what it uses.
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}

    fn visit_path(&mut self, path: &'ast syn::Path) {
        self.push(path.segments.iter().map(|s| s.ident.to_string()).collect());
        syn::visit::visit_path(self, path);
    }
}

/// The absolute module path a path names, if it starts inside the crate.
fn absolute(krate: &Crate, module: &[String], segments: &[String]) -> Option<Vec<String>> {
    let mut out = module.to_vec();
    let mut rest = segments;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            out.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        Some("super") => {
            while rest.first().map(String::as_str) == Some("super") {
                out.pop()?;
                rest = &rest[1..];
            }
        }
        Some(first) => {
            let mut child = module.to_vec();
            child.push(first.to_string());
            if !krate.modules.contains_key(&child) {
                return None;
            }
        }
        None => return None,
    }
    out.extend(rest.iter().cloned());
    Some(out)
}

/// The file of the longest module prefix of an absolute path.
fn target(krate: &Crate, abs: &[String]) -> usize {
    (0..=abs.len())
        .rev()
        .find_map(|n| krate.modules.get(&abs[..n]).copied())
        .expect("the crate root is a module")
}

struct Graph {
    names: Vec<String>,
    edges: BTreeMap<usize, BTreeSet<usize>>,
    /// The first path that made each edge.
    why: BTreeMap<(usize, usize), String>,
    long_fns: Vec<String>,
}

fn graph(root: &Path, krate: &Crate) -> Graph {
    let base = root.parent().unwrap();
    let names = krate
        .files
        .iter()
        .map(|f| f.path.strip_prefix(base).unwrap().display().to_string())
        .collect();
    let mut edges: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
    let mut why = BTreeMap::new();
    let mut long_fns = Vec::new();
    for (id, file) in krate.files.iter().enumerate() {
        let mut collector = PathCollector {
            module: file.module.clone(),
            ..PathCollector::default()
        };
        for item in &file.ast.items {
            collector.visit_item(item);
        }
        for (module, segments) in &collector.paths {
            if let Some(abs) = absolute(krate, module, segments) {
                let to = target(krate, &abs);
                if to != id {
                    edges.entry(id).or_default().insert(to);
                    why.entry((id, to)).or_insert_with(|| segments.join("::"));
                }
            }
        }
        for (name, line, len) in collector.fns {
            if len > MAX_FN_LINES {
                long_fns.push(format!(
                    "{}:{line} fn {name}: {len} lines",
                    file.path.display()
                ));
            }
        }
    }
    Graph {
        names,
        edges,
        why,
        long_fns,
    }
}

/// The strongly connected components of more than one file (Tarjan).
fn circles(g: &Graph) -> Vec<Vec<usize>> {
    struct State<'a> {
        g: &'a Graph,
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(s: &mut State, v: usize) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on_stack[v] = true;
        let succ: Vec<usize> = s.g.edges.get(&v).into_iter().flatten().copied().collect();
        for w in succ {
            match s.index[w] {
                None => {
                    visit(s, w);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(i) if s.on_stack[w] => s.low[v] = s.low[v].min(i),
                Some(_) => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on_stack[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort_unstable();
                s.out.push(comp);
            }
        }
    }
    let n = g.names.len();
    let mut s = State {
        g,
        index: vec![None; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(&mut s, v);
        }
    }
    s.out
}

fn describe(g: &Graph, comp: &[usize]) -> String {
    let mut lines = Vec::new();
    for &a in comp {
        for &b in g.edges.get(&a).into_iter().flatten() {
            if comp.contains(&b) {
                lines.push(format!(
                    "    {} -> {} ({})",
                    g.names[a],
                    g.names[b],
                    g.why[&(a, b)]
                ));
            }
        }
    }
    lines.join("\n")
}

/// The circles and long functions of every crate, as messages.
fn layout_problems(root: &Path) -> (Vec<String>, Vec<String>) {
    let mut circle_msgs = Vec::new();
    let mut fn_msgs = Vec::new();
    for krate_root in crate_roots(root) {
        let krate = load_crate(&krate_root);
        let g = graph(&krate_root, &krate);
        for comp in circles(&g) {
            circle_msgs.push(format!(
                "circle in {}:\n{}",
                krate_root.display(),
                describe(&g, &comp)
            ));
        }
        fn_msgs.extend(g.long_fns);
    }
    (circle_msgs, fn_msgs)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                rust_files(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

/// The module graph of every crate as ARCHITECTURE.md shows it: per crate a heading line
/// `crate: NAME`, then one line a file, `path → the files it imports` (paths relative to
/// the crate's `src/`, `·` for none).
fn module_graph_text(root: &Path) -> String {
    let mut out = String::new();
    for krate_root in crate_roots(root) {
        let krate = load_crate(&krate_root);
        let g = graph(&krate_root, &krate);
        let src = krate_root.parent().unwrap();
        let name = src.parent().unwrap().file_name().unwrap().to_string_lossy();
        let bin = krate_root.file_name().unwrap() == "main.rs";
        out.push_str(&format!(
            "crate: {name}{}\n",
            if bin { " (binary)" } else { "" }
        ));
        let rel = |i: usize| {
            krate.files[i]
                .path
                .strip_prefix(src)
                .unwrap()
                .display()
                .to_string()
        };
        let mut order: Vec<usize> = (0..krate.files.len()).collect();
        order.sort_by_key(|&i| rel(i));
        for i in order {
            let mut to: Vec<String> = g
                .edges
                .get(&i)
                .into_iter()
                .flatten()
                .map(|&j| rel(j))
                .collect();
            to.sort();
            let to = if to.is_empty() {
                "·".to_string()
            } else {
                to.join(", ")
            };
            out.push_str(&format!("{} → {to}\n", rel(i)));
        }
    }
    out
}

#[test]
fn architecture_md_shows_the_module_graph() {
    let root = workspace_root();
    let doc = fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let expected = module_graph_text(&root);
    assert!(
        doc.contains(&expected),
        "ARCHITECTURE.md's module graph is out of date; it should contain:\n{expected}"
    );
}

#[test]
fn files_form_a_one_way_graph_in_every_crate() {
    let (circles, _) = layout_problems(&workspace_root());
    assert!(circles.is_empty(), "{}", circles.join("\n"));
}

#[test]
fn no_function_outside_tests_is_over_100_lines() {
    let (_, long) = layout_problems(&workspace_root());
    assert!(long.is_empty(), "{}", long.join("\n"));
}

#[test]
fn no_file_is_over_700_lines() {
    let root = workspace_root();
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files);
    rust_files(&root.join("python/src"), &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = fs::read_to_string(f).unwrap().lines().count();
            (n > MAX_FILE_LINES).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "{}", long.join("\n"));
}
