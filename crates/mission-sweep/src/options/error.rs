//! [`OptionError`]: which option is wrong and how, rendered with the option
//! written as an `rpas` flag or as a keyword.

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
        allowed: &'static str,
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
    /// No such option.
    Unknown,
}

/// A bad option: which one, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render(Style::Keyword))]
pub struct OptionError {
    /// The option's name (`lost_link`).
    pub option: String,
    /// What is wrong.
    pub problem: Problem,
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
            Problem::Unknown => format!(
                "{me} is not a simulator option (the options: {})",
                SimOptions::NAMES.join(", ")
            ),
        }
    }
}
