//! The simulator flags, one set shared by `rpas fly`, `rpas sweep`,
//! `rpas rare` and `rpas report`: one flag per option declared in
//! [`mission_sweep::options::OPTIONS`] (every setting of [`SimSettings`]
//! plus the sweep's latency split and the minimum-altitude grid), built
//! from that declaration, so a flag accepts exactly what a Python keyword
//! accepts and says what its declaration says. A flag that is not given
//! keeps the base configuration (the mission's own, or `rpas fly
//! --compat`'s), so the same flags give the same [`SimRunnerFactory`] in
//! every subcommand; its `describe()` is what a sweep's manifest records,
//! and `rpas fly --from-sweep` rebuilds it from there.

use anyhow::{Context, Result};
use clap::{Arg, ArgMatches, Args, Command, FromArgMatches};
use mission_sim::{Mission, SimSettings};
use mission_sweep::SimRunnerFactory;
use mission_sweep::options::{OPTIONS, OptionDef, OptionKind, OptionValue, SimOptions, Style};

/// Simulator flags (see the module docs). Every flag is optional: one that
/// is not given keeps the base configuration.
#[derive(Debug, Clone, Default)]
pub(crate) struct SimArgs {
    options: SimOptions,
}

/// The value of a flag of `def`, parsed and checked as `SimOptions::set`
/// checks it.
fn parse(def: &'static OptionDef, text: &str) -> std::result::Result<OptionValue, String> {
    let value = match def.kind {
        OptionKind::Name(_) | OptionKind::Path => OptionValue::Text(text.to_string()),
        OptionKind::Number => OptionValue::Number(
            text.parse()
                .map_err(|_| format!("must be a number, got {text:?}"))?,
        ),
        OptionKind::Integer => OptionValue::Integer(
            text.parse()
                .map_err(|_| format!("must be a whole number, got {text:?}"))?,
        ),
    };
    let mut probe = SimOptions::default();
    probe.set(def.name, value.clone()).map_err(|e| {
        let message = e.render(Style::Flag);
        let me = def.flag();
        message
            .strip_prefix(&me)
            .map_or(message.clone(), |m| m.trim_start().to_string())
    })?;
    Ok(value)
}

/// The flag of `def`.
fn arg(def: &'static OptionDef) -> Arg {
    let mut a = Arg::new(def.name)
        .long(def.name.replace('_', "-"))
        .value_name(def.value_name)
        .help(def.doc)
        .required(false)
        .value_parser(move |s: &str| parse(def, s));
    if !matches!(def.kind, OptionKind::Name(_)) {
        a = a.allow_hyphen_values(true);
    }
    for other in def.conflicts {
        a = a.conflicts_with(*other);
    }
    a
}

impl Args for SimArgs {
    fn augment_args(cmd: Command) -> Command {
        OPTIONS.iter().fold(cmd, |cmd, def| cmd.arg(arg(def)))
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl FromArgMatches for SimArgs {
    fn from_arg_matches(matches: &ArgMatches) -> std::result::Result<Self, clap::Error> {
        let mut args = Self::default();
        args.update_from_arg_matches(matches)?;
        Ok(args)
    }

    fn update_from_arg_matches(
        &mut self,
        matches: &ArgMatches,
    ) -> std::result::Result<(), clap::Error> {
        for def in OPTIONS {
            if let Some(v) = matches.get_one::<OptionValue>(def.name) {
                self.options.set(def.name, v.clone()).map_err(|e| {
                    clap::Error::raw(
                        clap::error::ErrorKind::ValueValidation,
                        e.render(Style::Flag),
                    )
                })?;
            }
        }
        Ok(())
    }
}

impl SimArgs {
    /// The runner factory of `mission` (a preset name or a TOML path) with
    /// these flags over the mission's own configuration.
    pub(crate) fn factory(&self, mission: &str) -> Result<SimRunnerFactory> {
        self.factory_over(mission, None)
    }

    /// The runner factory of `mission` with these flags over `base` (the
    /// mission's own configuration when `None`).
    pub(crate) fn factory_over(
        &self,
        mission: &str,
        base: Option<SimSettings>,
    ) -> Result<SimRunnerFactory> {
        let mission = Mission::load(mission).context("--mission")?;
        self.options
            .factory_over(mission, base)
            .map_err(|e| anyhow::anyhow!(e.render(Style::Flag)))
    }

    /// The flags given (for `rpas fly --from-sweep`, which takes every
    /// setting from the sweep).
    pub(crate) fn given_flags(&self) -> Vec<String> {
        self.options
            .given()
            .iter()
            .map(|o| format!("--{}", o.replace('_', "-")))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CLI's flags, the Python keywords (`SimOptions::names`, which
    /// `rpas_c2.option_names()` returns) and the declared options are one
    /// set.
    #[test]
    fn the_flags_are_the_declared_options() {
        let cmd = SimArgs::augment_args(Command::new("t"));
        let flags: Vec<String> = cmd
            .get_arguments()
            .filter_map(|a| a.get_long().map(str::to_string))
            .collect();
        let names: Vec<String> = SimOptions::names()
            .iter()
            .map(|n| n.replace('_', "-"))
            .collect();
        assert_eq!(flags, names);
        let m = cmd
            .try_get_matches_from(["t", "--rtol", "1e-8", "--lost-link", "hold-last"])
            .unwrap();
        let args = SimArgs::from_arg_matches(&m).unwrap();
        assert_eq!(args.given_flags(), ["--lost-link", "--rtol"]);
    }
}
