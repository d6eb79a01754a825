//! A mistyped subcommand: `gemscope rendr` would otherwise be read as a scene file named
//! `rendr` ("cannot read the file"), because the viewer takes a file as its one argument.

use clap::CommandFactory;

/// The error for a viewer argument that is no file but looks like a command: the nearest
/// subcommand when one is within two edits (Levenshtein distance), else the list of them.
pub(super) fn not_a_file(arg: &std::path::Path) -> Option<String> {
    let name = arg.to_str()?;
    if arg.exists() || name == "default" || arg.extension().is_some() || name.contains('/') {
        return None;
    }
    let cmd = super::Cli::command();
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    let nearest = names
        .iter()
        .map(|n| (edits(name, n), n))
        .min()
        .filter(|(d, _)| *d <= 2);
    Some(match nearest {
        Some((_, n)) => {
            format!("`{name}` is neither a file nor a command; did you mean `gemscope {n}`?")
        }
        None => format!(
            "`{name}` is neither a file nor a command (commands: {})",
            names.join(", ")
        ),
    })
}

/// Levenshtein distance (Wagner–Fischer, one row).
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    #[test]
    fn edit_distances() {
        assert_eq!(super::edits("rendr", "render"), 1);
        assert_eq!(super::edits("bnech", "bench"), 2);
        assert_eq!(super::edits("", "abc"), 3);
    }
}
