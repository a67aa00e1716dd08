//! The documentation's own checks, over README.md and every page under docs/:
//! - every relative link and image lands on a file inside the repository (a `../` that climbs
//!   out of it fails), and on a heading of the page when it names one;
//! - every page under docs/ is one click from README.md and from docs/README.md;
//! - the README stays a front door (≤ 200 lines) that opens with the two commands, its test
//!   command the one `.ci/run` runs;
//! - every fenced YAML block says what it is: `yaml scenario` must load with the planner's
//!   scenario loader, `yaml job` with the job loader (both as a file saved at the repository
//!   root), `yaml fragment` is skipped by name; an unmarked YAML block fails.
//!
//! The checks take a page's text, so the tests at the end run them on broken pages too.
mod common;

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// The README may not grow past this (issue 21: the README is the front door).
const README_MAX_LINES: usize = 200;

// ---------------------------------------------------------------------------------------------
// Reading markdown: fenced blocks, prose, links, headings.

/// A fenced code block: the line of its opening fence (1-based), its info string and body.
struct Fence {
    line: usize,
    info: String,
    body: String,
}

/// A page split into its fenced blocks and its prose paragraphs (first line, text).
struct Parsed {
    fences: Vec<Fence>,
    paragraphs: Vec<(usize, String)>,
}

/// Opening fence: up to three spaces, then at least three backticks or tildes.
fn fence_open(line: &str) -> Option<(char, usize, &str)> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    let rest = &line[indent..];
    let c = rest.chars().next()?;
    if indent > 3 || (c != '`' && c != '~') {
        return None;
    }
    let n = rest.chars().take_while(|&x| x == c).count();
    let info = rest[n..].trim();
    // A backtick fence's info string holds no backtick (CommonMark): "```` ```x ````" at the
    // start of a line is a code span, not a fence.
    (n >= 3 && !(c == '`' && info.contains('`'))).then_some((c, n, info))
}

fn parse(text: &str) -> Parsed {
    let mut parsed = Parsed {
        fences: Vec::new(),
        paragraphs: Vec::new(),
    };
    let mut open: Option<(char, usize, Fence)> = None;
    let mut para: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        if let Some((c, n, mut fence)) = open.take() {
            let closes =
                fence_open(line).is_some_and(|(d, m, rest)| d == c && m >= n && rest.is_empty());
            if closes {
                parsed.fences.push(fence);
            } else {
                fence.body.push_str(line);
                fence.body.push('\n');
                open = Some((c, n, fence));
            }
            continue;
        }
        if let Some((c, n, info)) = fence_open(line) {
            parsed.paragraphs.extend(para.take());
            let fence = Fence {
                line: i + 1,
                info: info.to_string(),
                body: String::new(),
            };
            open = Some((c, n, fence));
        } else if line.trim().is_empty() {
            parsed.paragraphs.extend(para.take());
        } else {
            let p = para.get_or_insert_with(|| (i + 1, String::new()));
            p.1.push_str(line);
            p.1.push('\n');
        }
    }
    parsed.paragraphs.extend(para);
    // An unclosed fence runs to the end of the page, as a renderer shows it.
    parsed.fences.extend(open.map(|(_, _, f)| f));
    parsed
}

/// `text` with every inline code span blanked (newlines kept, so line numbers stay right):
/// a link written as code is not a link.
fn blank_code_spans(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = chars.clone();
    let run = |at: usize| chars[at..].iter().take_while(|&&c| c == '`').count();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '`' {
            i += 1;
            continue;
        }
        let n = run(i);
        // The span closes at the next run of exactly n backticks; without one the run is text.
        let mut j = i + n;
        let close = loop {
            if j >= chars.len() {
                break None;
            }
            if chars[j] == '`' {
                let m = run(j);
                if m == n {
                    break Some(j);
                }
                j += m;
            } else {
                j += 1;
            }
        };
        match close {
            Some(j) => {
                for c in &mut out[i..j + n] {
                    if *c != '\n' {
                        *c = ' ';
                    }
                }
                i = j + n;
            }
            None => i += n,
        }
    }
    out.into_iter().collect()
}

/// The target of an inline link or image whose `](` ends at `rest`'s start.
fn inline_target(rest: &str) -> Option<String> {
    let rest = rest.trim_start();
    if let Some(r) = rest.strip_prefix('<') {
        return r.find('>').map(|e| r[..e].to_string());
    }
    let mut depth = 0;
    for (k, c) in rest.char_indices() {
        match c {
            '(' => depth += 1,
            ')' if depth == 0 => return Some(rest[..k].to_string()),
            ')' => depth -= 1,
            c if c.is_whitespace() => return Some(rest[..k].to_string()),
            _ => {}
        }
    }
    None
}

/// Every link target in a page's prose, with its line: inline links and images
/// (`[text](target)`, `![alt](target)`), reference definitions (`[label]: target`) and HTML
/// `href="…"` / `src="…"`.
fn links(parsed: &Parsed) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (first, para) in &parsed.paragraphs {
        let text = blank_code_spans(para);
        let line_of = |at: usize| first + text[..at].matches('\n').count();
        for (at, _) in text.match_indices("](") {
            if let Some(t) = inline_target(&text[at + 2..]) {
                found.push((line_of(at), t));
            }
        }
        for attr in ["href=\"", "src=\""] {
            for (at, _) in text.match_indices(attr) {
                let rest = &text[at + attr.len()..];
                if let Some(e) = rest.find('"') {
                    found.push((line_of(at), rest[..e].to_string()));
                }
            }
        }
        let mut offset = 0;
        for line in text.split_inclusive('\n') {
            let l = line.trim_start();
            if let Some(def) = l.strip_prefix('[').and_then(|r| r.split_once("]:")) {
                if let Some(t) = def.1.split_whitespace().next() {
                    found.push((line_of(offset), t.to_string()));
                }
            }
            offset += line.len();
        }
    }
    found
}

/// GitHub's anchor for a heading: lower case, every character but letters, digits, `-`, `_`
/// and spaces dropped, spaces turned into `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors a page offers: its headings' slugs (a repeated one gets `-1`, `-2`, … as on
/// GitHub) and HTML `id`/`name` attributes.
fn anchors(parsed: &Parsed) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::new();
    for (_, para) in &parsed.paragraphs {
        for line in para.lines() {
            let hashes = line.chars().take_while(|&c| c == '#').count();
            let is_heading = (1..=6).contains(&hashes) && line[hashes..].starts_with(' ');
            if is_heading {
                let s = slug(line[hashes..].trim_end_matches('#'));
                let n = seen.entry(s.clone()).or_insert(0);
                out.push(if *n == 0 {
                    s.clone()
                } else {
                    format!("{s}-{n}")
                });
                *n += 1;
            }
            for attr in ["id=\"", "name=\""] {
                for (at, _) in line.match_indices(attr) {
                    let rest = &line[at + attr.len()..];
                    if let Some(e) = rest.find('"') {
                        out.push(rest[..e].to_string());
                    }
                }
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The checks.

fn repo_root() -> PathBuf {
    common::root()
        .canonicalize()
        .expect("the repository root exists")
}

/// README.md and every markdown page under docs/, relative to the root, sorted.
fn doc_pages(root: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(root.join(dir)).expect("docs/ is readable");
        for entry in entries.flatten() {
            let rel = dir.join(entry.file_name());
            if entry.path().is_dir() {
                walk(root, &rel, out);
            } else if rel.extension().is_some_and(|e| e == "md") {
                out.push(rel);
            }
        }
    }
    let mut pages = vec![PathBuf::from("README.md")];
    walk(root, Path::new("docs"), &mut pages);
    pages.sort();
    pages
}

fn read(root: &Path, page: &Path) -> String {
    std::fs::read_to_string(root.join(page))
        .unwrap_or_else(|e| panic!("{}: cannot read: {e}", page.display()))
}

/// `%20` and friends, as a browser decodes them before asking for the file.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = s
            .get(i + 1..i + 3)
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(b)) => {
                out.push(b);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `target` seen from the directory `from` (both relative to the root), without leaving the
/// root at any step; `None` if it climbs out.
fn resolve_inside(from: &Path, target: &str) -> Option<PathBuf> {
    let mut parts: Vec<_> = from.components().collect();
    for c in Path::new(target).components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::Normal(_) => parts.push(c),
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(parts.iter().collect())
}

/// What is wrong with one link of `page`, if anything.
fn link_problem(root: &Path, page: &Path, own: &Parsed, target: &str) -> Option<String> {
    let lower = target.to_ascii_lowercase();
    if ["http://", "https://", "mailto:"]
        .iter()
        .any(|p| lower.starts_with(p))
    {
        return None;
    }
    if target.is_empty() {
        return Some("an empty link".into());
    }
    let (path, anchor) = target.split_once('#').unwrap_or((target, ""));
    let path = percent_decode(path.split('?').next().unwrap_or(""));
    if path.contains(':') {
        return Some(format!("`{target}` is not a relative link"));
    }
    if path.starts_with('/') {
        return Some(format!("`{target}` is absolute: link relative to the page"));
    }
    let file = if path.is_empty() {
        page.to_path_buf()
    } else {
        let dir = page.parent().unwrap_or(Path::new(""));
        let Some(rel) = resolve_inside(dir, &path) else {
            return Some(format!("`{target}` leads out of the repository"));
        };
        let full = root.join(&rel);
        let Ok(real) = full.canonicalize() else {
            return Some(format!("`{target}`: no such file ({})", rel.display()));
        };
        if !real.starts_with(root) {
            return Some(format!("`{target}` resolves outside the repository"));
        }
        rel
    };
    let is_markdown = file.extension().is_some_and(|e| e == "md");
    if anchor.is_empty() || !is_markdown {
        return None;
    }
    let offered = if file == page {
        anchors(own)
    } else {
        anchors(&parse(&read(root, &file)))
    };
    let want = percent_decode(anchor).to_lowercase();
    (!offered.contains(&want)).then(|| {
        format!(
            "`{target}`: {} has no heading with anchor #{want}",
            file.display()
        )
    })
}

/// Every broken link of one page, as `page:line: problem`, and how many links it has.
fn link_problems(root: &Path, page: &Path, text: &str) -> (Vec<String>, usize) {
    let parsed = parse(text);
    let found = links(&parsed);
    let problems = found
        .iter()
        .filter_map(|(line, t)| {
            link_problem(root, page, &parsed, t).map(|p| format!("{}:{line}: {p}", page.display()))
        })
        .collect();
    (problems, found.len())
}

/// What the YAML blocks of the pages held.
#[derive(Default, Debug)]
struct Tally {
    scenarios: usize,
    jobs: usize,
    fragments: Vec<String>,
}

/// A job block, loaded as a job file saved at the repository root: the job loader reads it,
/// and the robot it names (resolved as the loader resolves it) must load too.
fn job_problem(root: &Path, at: &str, body: &str) -> Option<String> {
    let stem = at.replace(['/', ':', '.'], "-");
    let file = common::tmp_in("docs-jobs", &format!("{stem}.yaml"));
    std::fs::write(&file, body).expect("the temporary directory is writable");
    let dir = file.parent().expect("a file has a folder");
    let loaded = job::Job::load(&file);
    let _ = std::fs::remove_file(&file);
    let job = match loaded {
        Ok(job) => job,
        Err(e) => return Some(format!("job does not load: {e}")),
    };
    let Ok(rel) = job.robot.strip_prefix(dir) else {
        return Some(format!(
            "job robot `{}` is not inside the repository when saved at its root",
            job.robot.display()
        ));
    };
    let robot = resolve_inside(Path::new(""), &rel.to_string_lossy())
        .map(|r| root.join(r))
        .filter(|r| r.is_file());
    match robot.map(|r| kinematics::RobotDescription::load(&r)) {
        Some(Ok(_)) => None,
        Some(Err(e)) => Some(format!("job robot does not load: {e}")),
        None => Some(format!(
            "job robot `{}` is not a file of the repository",
            rel.display()
        )),
    }
}

/// Every YAML block of one page checked by its mark.
fn yaml_problems(root: &Path, page: &Path, text: &str, tally: &mut Tally) -> Vec<String> {
    let mut problems = Vec::new();
    for fence in parse(text).fences {
        let mut words = fence.info.split_whitespace();
        let lang = words.next().unwrap_or("").to_ascii_lowercase();
        if lang != "yaml" && lang != "yml" {
            continue;
        }
        let at = format!("{}:{}", page.display(), fence.line);
        match words.next() {
            Some("scenario") => {
                tally.scenarios += 1;
                if let Err(e) = planner::Scenario::from_source(&fence.body, Path::new(&at), root) {
                    problems.push(format!("{at}: scenario does not load: {e}"));
                }
            }
            Some("job") => {
                tally.jobs += 1;
                problems.extend(job_problem(root, &at, &fence.body).map(|p| format!("{at}: {p}")));
            }
            Some("fragment") => tally.fragments.push(at),
            other => problems.push(format!(
                "{at}: a YAML block must say what it is: `yaml scenario`, `yaml job` or \
                 `yaml fragment` (it says {other:?})"
            )),
        }
    }
    problems
}

fn assert_none(what: &str, problems: &[String]) {
    assert!(problems.is_empty(), "{what}:\n  {}", problems.join("\n  "));
}

// ---------------------------------------------------------------------------------------------
// The repository's pages.

#[test]
fn every_relative_link_resolves_inside_the_repository() {
    let root = repo_root();
    let mut problems = Vec::new();
    let mut total = 0;
    for page in doc_pages(&root) {
        let (p, n) = link_problems(&root, &page, &read(&root, &page));
        problems.extend(p);
        total += n;
    }
    println!("checked {total} links");
    assert!(total > 0, "no links found: the link parser is broken");
    assert_none("broken links", &problems);
}

#[test]
fn every_doc_page_is_one_click_from_both_indexes() {
    let root = repo_root();
    let linked_from = |index: &str| -> Vec<PathBuf> {
        let page = PathBuf::from(index);
        let dir = page.parent().unwrap_or(Path::new("")).to_path_buf();
        links(&parse(&read(&root, &page)))
            .into_iter()
            .filter_map(|(_, t)| {
                let path = t.split('#').next().unwrap_or("").to_string();
                resolve_inside(&dir, &percent_decode(&path))
            })
            .collect()
    };
    let mut problems = Vec::new();
    for index in ["README.md", "docs/README.md"] {
        let linked = linked_from(index);
        for page in doc_pages(&root) {
            if page.starts_with("docs") && page != Path::new(index) && !linked.contains(&page) {
                problems.push(format!("{index} does not link {}", page.display()));
            }
        }
    }
    assert_none("pages not one click away", &problems);
}

#[test]
fn readme_opens_with_the_two_commands_and_stays_short() {
    let root = repo_root();
    let readme = read(&root, Path::new("README.md"));
    let lines = readme.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines (at most {README_MAX_LINES}): move the detail to docs/"
    );
    let ci = read(&root, Path::new(".ci/run"));
    let ci_test = ci
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("cargo test"))
        .expect(".ci/run runs cargo test");
    let first = parse(&readme)
        .fences
        .into_iter()
        .next()
        .expect("README.md has a code block");
    let commands: Vec<&str> = first.body.lines().map(str::trim).collect();
    assert!(
        first.line <= 5,
        "the two commands must open the README (first block at line {})",
        first.line
    );
    assert!(
        commands.contains(&ci_test),
        "README's first block {commands:?} must hold the test command CI runs: `{ci_test}`"
    );
    assert!(
        commands
            .iter()
            .any(|c| c.starts_with("cargo run --release -p planner-cli -- plan ")),
        "README's first block {commands:?} must hold the command that plans the bundled example"
    );
}

#[test]
fn every_yaml_block_is_marked_and_every_scenario_and_job_loads() {
    let root = repo_root();
    let mut tally = Tally::default();
    let mut problems = Vec::new();
    for page in doc_pages(&root) {
        problems.extend(yaml_problems(&root, &page, &read(&root, &page), &mut tally));
    }
    println!(
        "{} scenarios and {} jobs loaded; fragments skipped: {:?}",
        tally.scenarios, tally.jobs, tally.fragments
    );
    assert_none("YAML blocks", &problems);
    assert!(
        tally.scenarios > 0,
        "no `yaml scenario` block found: the docs must show at least one loadable scenario"
    );
}

// ---------------------------------------------------------------------------------------------
// The checks fail where they must (pages that are not in the repository).

#[test]
fn broken_links_are_reported_each_with_its_line() {
    let root = repo_root();
    let page = Path::new("docs/broken.md");
    let text = "# Top\n\n\
        [fine](../README.md) [fine too](commands.md#plan) [here](#top) ![img](img/foxglove-wall.png)\n\
        [web](https://example.org/x) `[code](nowhere.md)`\n\
        [missing](no-such-page.md)\n\
        [out](../../shared/docs/spec.md)\n\
        [heading](commands.md#no-such-heading) [own](#nope)\n\
        ![gone](img/no-such.png)\n\
        [wrapped\ntext](nowhere-either.md)\n\
        ```\n[in a block](ignored.md)\n```\n\
        [ref]: ./missing-ref.md\n\n\
        ```` ```yaml x ```` is a code span, not a fence: [late](late-missing.md)\n";
    let (problems, _) = link_problems(&root, page, text);
    let lines: Vec<&str> = problems
        .iter()
        .map(|p| p.split(": ").next().unwrap_or(""))
        .collect();
    assert_eq!(
        lines,
        [
            "docs/broken.md:5",
            "docs/broken.md:6",
            "docs/broken.md:7",
            "docs/broken.md:7",
            "docs/broken.md:8",
            "docs/broken.md:10",
            "docs/broken.md:14",
            "docs/broken.md:16"
        ],
        "{problems:#?}"
    );
    assert!(
        problems[1].contains("leads out of the repository"),
        "{}",
        problems[1]
    );
    assert!(
        problems[2].contains("no heading with anchor #no-such-heading"),
        "{}",
        problems[2]
    );
}

#[test]
fn broken_and_unmarked_yaml_blocks_are_reported() {
    let root = repo_root();
    // The demo wall as a file saved at the root; each variant breaks it in one way.
    let scenario = read(&root, Path::new("examples/wall.yaml")).replace("../robots/", "robots/");
    let typo = scenario.replace("normal_force_n:", "normal_force:");
    let wrong_robot = scenario.replace("robots/v1.yaml", "../robots/v1.yaml");
    let out_of_range = scenario.replace("critical_percent: 10", "critical_percent: 150");
    let page = format!(
        "```yaml scenario\n{scenario}```\n\n```yaml scenario\n{typo}```\n\n\
         ```yaml scenario\n{wrong_robot}```\n\n```yaml scenario\n{out_of_range}```\n\n\
         ```yaml\nprocess: {{}}\n```\n\n```yaml fragment\nprocess: {{}}\n```\n\n\
         ```yaml job\nrobot: robots/v1.yaml\n```\n"
    );
    let mut tally = Tally::default();
    let problems = yaml_problems(&root, Path::new("docs/broken.md"), &page, &mut tally);
    assert_eq!(problems.len(), 5, "{problems:#?}");
    assert!(problems[0].contains("normal_force"), "{}", problems[0]);
    assert!(problems[1].contains("robot"), "{}", problems[1]);
    assert!(problems[2].contains("critical_percent"), "{}", problems[2]);
    assert!(
        problems[3].contains("must say what it is"),
        "{}",
        problems[3]
    );
    assert!(problems[4].contains("job does not load"), "{}", problems[4]);
    assert_eq!(
        (tally.scenarios, tally.jobs, tally.fragments.len()),
        (4, 1, 1)
    );
}

#[test]
fn slugs_follow_github() {
    assert_eq!(slug("Polygon regions"), "polygon-regions");
    assert_eq!(
        slug("Effort limits and where they come from (**S**)"),
        "effort-limits-and-where-they-come-from-s"
    );
    assert_eq!(
        slug("`zmpath_PlanRequest_v3` — size 16 448, alignment 8"),
        "zmpath_planrequest_v3--size-16-448-alignment-8"
    );
    assert_eq!(
        slug("ZMP and stability (thesis §4.6, corrected)"),
        "zmp-and-stability-thesis-46-corrected"
    );
}
