//! What a long command shows while it works: stage lines on standard error always (they are
//! the log of the run), progress bars only on a terminal.

use std::io::IsTerminal;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// Lines and bars for one command.
#[derive(Debug, Clone)]
pub struct Progress {
    multi: Option<MultiProgress>,
}

impl Progress {
    /// Bars when `bars` is set and standard error is a terminal; lines in every case.
    pub fn new(bars: bool) -> Progress {
        Progress {
            multi: (bars && std::io::stderr().is_terminal()).then(MultiProgress::new),
        }
    }

    /// No bars, lines only.
    pub fn lines_only() -> Progress {
        Progress { multi: None }
    }

    /// Whether bars are drawn.
    pub fn has_bars(&self) -> bool {
        self.multi.is_some()
    }

    /// The bars' container, for stages that draw their own (training).
    pub fn multi(&self) -> Option<&MultiProgress> {
        self.multi.as_ref()
    }

    /// One log line on standard error (above the bars when there are any).
    pub fn line(&self, msg: impl AsRef<str>) {
        match &self.multi {
            Some(m) if m.println(msg.as_ref()).is_ok() => {}
            _ => eprintln!("{}", msg.as_ref()),
        }
    }

    /// A counting bar (`{prefix} [bar] pos/len unit`), or `None` without a terminal.
    pub fn bar(&self, len: u64, prefix: &str, unit: &str) -> Option<ProgressBar> {
        let multi = self.multi.as_ref()?;
        let b = multi.add(ProgressBar::new(len));
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{msg}} ({{elapsed}}, eta {{eta}})"
        )) {
            b.set_style(style);
        }
        b.set_prefix(prefix.to_string());
        Some(b)
    }
}
