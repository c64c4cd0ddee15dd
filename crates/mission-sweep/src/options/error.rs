//! [`OptionError`]: which option is wrong and how, rendered with the option
//! written as an `rpas` flag or as a keyword.

use mission_sim::SimError;
use rcp_metrics::Compact;

use super::SimOptions;

/// What is wrong with an option.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Problem {
    /// A value outside its range: `must be {allowed}, got {value}`.
    Range {
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A name that is not one of the allowed ones.
    Name {
        /// The name given.
        value: String,
        /// The allowed names.
        allowed: String,
    },
    /// The option needs another one set to a value.
    Needs {
        /// The other option.
        other: &'static str,
        /// Its value.
        value: &'static str,
    },
    /// The option cannot be combined with another one.
    Conflicts {
        /// The other option.
        other: &'static str,
    },
    /// A value of the wrong type (a name for a number, ...).
    Type {
        /// What is expected.
        expected: &'static str,
    },
    /// A value that cannot be used, and why (a file that cannot be read).
    Invalid {
        /// Why.
        reason: String,
    },
    /// No such option.
    Unknown,
}

/// A bad option: which one, and what is wrong. Its message is
/// [`OptionError::render`] in the keyword style; its
/// [`source`](std::error::Error::source) is the simulator's error it
/// translates, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionError {
    /// The option's name (`lost_link`).
    pub option: String,
    /// What is wrong.
    pub problem: Problem,
    /// The simulator's error this one translates (a setting the
    /// simulator refused, named by its field there), if any. Boxed: it is
    /// larger than the rest of the error.
    pub source: Option<Box<SimError>>,
}

impl std::fmt::Display for OptionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.render(Style::Keyword))
    }
}

/// Written by hand rather than derived: `source()` returns the boxed
/// [`SimError`] itself (so that it downcasts to `SimError`), not its box.
impl std::error::Error for OptionError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// How an option's name is written in a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// As an `rpas` flag: `--lost-link`.
    Flag,
    /// As a keyword argument: `lost_link`.
    Keyword,
}

fn spelled(name: &str, style: Style) -> String {
    match style {
        Style::Flag => format!("--{}", name.replace('_', "-")),
        Style::Keyword => name.to_string(),
    }
}

impl OptionError {
    /// The error of `option`.
    pub(super) fn new(option: &str, problem: Problem) -> Self {
        Self {
            option: option.to_string(),
            problem,
            source: None,
        }
    }

    /// The same error, caused by the simulator's `source`.
    pub(super) fn caused_by(self, source: SimError) -> Self {
        Self {
            source: Some(Box::new(source)),
            ..self
        }
    }

    /// A value of `option` outside `allowed`.
    pub(super) fn range(option: &str, value: f64, allowed: &'static str) -> Self {
        Self::new(option, Problem::Range { value, allowed })
    }

    /// The message with option names written in `style`.
    #[must_use]
    pub fn render(&self, style: Style) -> String {
        let me = spelled(&self.option, style);
        match &self.problem {
            Problem::Range { value, allowed } => {
                format!("{me} must be {allowed}, got {}", Compact(*value))
            }
            Problem::Name { value, allowed } => {
                format!("{me} must be one of {allowed}, got {value:?}")
            }
            Problem::Needs { other, value } => {
                let other = spelled(other, style);
                match style {
                    Style::Flag => format!("{me} needs {other} {value}"),
                    Style::Keyword => format!("{me} needs {other}={value:?}"),
                }
            }
            Problem::Conflicts { other } => {
                format!("{me} cannot be combined with {}", spelled(other, style))
            }
            Problem::Type { expected } => format!("{me} must be {expected}"),
            Problem::Invalid { reason } => format!("{me}: {reason}"),
            Problem::Unknown => format!(
                "{me} is not a simulator option (the options: {})",
                SimOptions::names().join(", ")
            ),
        }
    }
}
