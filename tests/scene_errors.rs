//! Every error in a scene file names its line and its key (or says it is in a comment): the
//! shipped scenes, each cut short in the middle of every line, with every line dropped, with
//! every `=` removed, and with a stray character at the start of every value.

use gemscope::scene::parse;

fn mutations(text: &str) -> Vec<(String, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut start = 0;
    for (i, l) in lines.iter().enumerate() {
        out.push((
            format!("cut in line {}", i + 1),
            text[..start + l.len() / 2].to_string(),
        ));
        let mut dropped = lines.clone();
        dropped.remove(i);
        out.push((format!("line {} dropped", i + 1), dropped.join("\n")));
        if l.contains('=') {
            let mut m = lines.clone();
            let no_eq = l.replacen('=', " ", 1);
            m[i] = &no_eq;
            out.push((format!("no `=` in line {}", i + 1), m.join("\n")));
            let stray = l.replacen("= ", "= §", 1);
            let mut m = lines.clone();
            m[i] = &stray;
            out.push((format!("stray character in line {}", i + 1), m.join("\n")));
        }
        start += l.len() + 1;
    }
    out
}

#[test]
fn every_error_of_a_damaged_scene_names_its_line_and_key() {
    let mut files: Vec<_> = std::fs::read_dir("scenes")
        .expect("scenes")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let (mut errors, mut unnamed) = (0, Vec::new());
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read");
        for (what, damaged) in mutations(&text) {
            let Err(e) = parse(&damaged, &f.display().to_string(), &[]) else {
                continue;
            };
            errors += 1;
            let comment = e.message.starts_with("in a comment");
            if e.line.is_none() || (e.key.is_none() && !comment) {
                unnamed.push(format!("{} ({what}): {e}", f.display()));
            }
        }
    }
    assert!(errors > 500, "only {errors} errors");
    assert!(
        unnamed.is_empty(),
        "{} of {errors} errors lack a line or key:\n{}",
        unnamed.len(),
        unnamed[..unnamed.len().min(20)].join("\n")
    );
}
