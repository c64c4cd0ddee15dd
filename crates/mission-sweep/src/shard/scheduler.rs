//! Shards from a scheduler's environment: a Slurm job-array task knows its
//! shard from `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_MIN` and
//! `SLURM_ARRAY_TASK_COUNT`, so its job script needs no arithmetic.

use super::Shard;
use crate::error::SweepError;

/// The task's index in its job array.
const SLURM_ARRAY_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
/// The lowest index of the job array (`0` for `--array=0-3`, `1` for
/// `--array=1-4`).
const SLURM_ARRAY_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// The highest index of the job array.
const SLURM_ARRAY_TASK_MAX: &str = "SLURM_ARRAY_TASK_MAX";
/// The number of tasks of the job array.
const SLURM_ARRAY_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
/// The step between indices of the job array (`--array=0-6:2` has step 2).
const SLURM_ARRAY_TASK_STEP: &str = "SLURM_ARRAY_TASK_STEP";

/// What to tell a user whose array is not `--array=A-B`.
const CONTIGUOUS: &str = "the shards need a contiguous job array (sbatch --array=A-B, step 1)";

impl Shard {
    /// The shard of a Slurm job-array task, read through `var` (for the
    /// process's environment, `|name| std::env::var(name).ok()`): shard
    /// index `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of
    /// `SLURM_ARRAY_TASK_COUNT`, so `--array=1-4` and `--array=0-3` both give
    /// the shards `1/4 ..= 4/4`. A requeued task (preemption, `--requeue`,
    /// `scontrol requeue`, a node failure) keeps its variables and so its
    /// shard.
    ///
    /// `SLURM_ARRAY_TASK_MAX` and `SLURM_ARRAY_TASK_STEP`, where set, must
    /// describe a contiguous array (`MAX - MIN + 1 == COUNT`, step 1): the
    /// indices of `--array=0-6:2` or `--array=1,4,9` are not shards `1..=M`.
    ///
    /// # Errors
    /// [`SweepError::SlurmArray`] naming the variable that is missing, not a
    /// number, or inconsistent with the others.
    pub fn from_slurm_env(var: impl Fn(&str) -> Option<String>) -> Result<Self, SweepError> {
        let id = slurm_number(&var, SLURM_ARRAY_TASK_ID)?;
        let min = slurm_number(&var, SLURM_ARRAY_TASK_MIN)?;
        let count = slurm_number(&var, SLURM_ARRAY_TASK_COUNT)?;
        let inconsistent = |variable: &'static str, problem: &'static str| SweepError::SlurmArray {
            variable,
            value: var(variable),
            problem,
        };
        if count == 0 {
            return Err(inconsistent(SLURM_ARRAY_TASK_COUNT, "must be >= 1"));
        }
        if let Some(step) = optional_number(&var, SLURM_ARRAY_TASK_STEP)?
            && step != 1
        {
            return Err(inconsistent(SLURM_ARRAY_TASK_STEP, CONTIGUOUS));
        }
        if let Some(max) = optional_number(&var, SLURM_ARRAY_TASK_MAX)?
            && (max < min || max - min != count - 1)
        {
            return Err(inconsistent(SLURM_ARRAY_TASK_MAX, CONTIGUOUS));
        }
        if id < min || id - min >= count {
            return Err(inconsistent(
                SLURM_ARRAY_TASK_ID,
                "must lie in SLURM_ARRAY_TASK_MIN .. SLURM_ARRAY_TASK_MIN + SLURM_ARRAY_TASK_COUNT",
            ));
        }
        Ok(Self {
            index: id - min,
            count,
        })
    }
}

/// The value of the Slurm variable `name` as a `u32`.
fn slurm_number(
    var: &impl Fn(&str) -> Option<String>,
    name: &'static str,
) -> Result<u32, SweepError> {
    optional_number(var, name)?.ok_or(SweepError::SlurmArray {
        variable: name,
        value: None,
        problem: "run rpas as a task of a Slurm job array (sbatch --array=1-M), or give --shard K/M",
    })
}

/// The value of the Slurm variable `name` as a `u32`, `None` if unset.
fn optional_number(
    var: &impl Fn(&str) -> Option<String>,
    name: &'static str,
) -> Result<Option<u32>, SweepError> {
    let Some(text) = var(name) else {
        return Ok(None);
    };
    text.trim()
        .parse()
        .map(Some)
        .map_err(|_| SweepError::SlurmArray {
            variable: name,
            value: Some(text),
            problem: "must be a non-negative integer",
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lookup over `pairs` standing in for the environment.
    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| (*v).to_string())
        }
    }

    fn array(id: &str, min: &str, max: &str, count: &str) -> Result<Shard, SweepError> {
        Shard::from_slurm_env(env(&[
            (SLURM_ARRAY_TASK_ID, id),
            (SLURM_ARRAY_TASK_MIN, min),
            (SLURM_ARRAY_TASK_MAX, max),
            (SLURM_ARRAY_TASK_COUNT, count),
            (SLURM_ARRAY_TASK_STEP, "1"),
        ]))
    }

    fn variable_of(e: &SweepError) -> &'static str {
        match e {
            SweepError::SlurmArray { variable, .. } => variable,
            other => panic!("not a Slurm error: {other}"),
        }
    }

    #[test]
    fn arrays_from_one_and_from_zero_give_the_same_shards() {
        for k in 1..=4u32 {
            let one = array(&k.to_string(), "1", "4", "4").unwrap();
            let zero = array(&(k - 1).to_string(), "0", "3", "4").unwrap();
            assert_eq!(one, zero);
            assert_eq!(one.to_string(), format!("{k}/4"));
        }
        // An array starting anywhere (`--array=100-101`).
        assert_eq!(
            array("101", "100", "101", "2").unwrap(),
            Shard { index: 1, count: 2 }
        );
    }

    #[test]
    fn max_and_step_are_optional() {
        let shard = Shard::from_slurm_env(env(&[
            (SLURM_ARRAY_TASK_ID, "3"),
            (SLURM_ARRAY_TASK_MIN, "1"),
            (SLURM_ARRAY_TASK_COUNT, "8"),
        ]))
        .unwrap();
        assert_eq!(shard, Shard { index: 2, count: 8 });
    }

    #[test]
    fn outside_an_array_task_the_missing_variable_is_named() {
        let e = Shard::from_slurm_env(env(&[])).unwrap_err();
        assert_eq!(variable_of(&e), SLURM_ARRAY_TASK_ID);
        let text = e.to_string();
        assert!(text.contains("shard = slurm"), "{text}");
        assert!(text.contains("SLURM_ARRAY_TASK_ID is not set"), "{text}");
        assert!(text.contains("--shard K/M"), "{text}");
        let e = Shard::from_slurm_env(env(&[(SLURM_ARRAY_TASK_ID, "1")])).unwrap_err();
        assert_eq!(variable_of(&e), SLURM_ARRAY_TASK_MIN);
    }

    #[test]
    fn stepped_sparse_or_inconsistent_arrays_are_refused() {
        // --array=0-6:2: four tasks 0, 2, 4, 6.
        let e = Shard::from_slurm_env(env(&[
            (SLURM_ARRAY_TASK_ID, "4"),
            (SLURM_ARRAY_TASK_MIN, "0"),
            (SLURM_ARRAY_TASK_MAX, "6"),
            (SLURM_ARRAY_TASK_COUNT, "4"),
            (SLURM_ARRAY_TASK_STEP, "2"),
        ]))
        .unwrap_err();
        assert_eq!(variable_of(&e), SLURM_ARRAY_TASK_STEP);
        assert!(e.to_string().contains("contiguous"), "{e}");
        // --array=1,4,9: three tasks between 1 and 9.
        let e = array("4", "1", "9", "3").unwrap_err();
        assert_eq!(variable_of(&e), SLURM_ARRAY_TASK_MAX);
        // An index outside the array, a zero count, a non-number.
        assert_eq!(
            variable_of(&array("5", "1", "4", "4").unwrap_err()),
            SLURM_ARRAY_TASK_ID
        );
        assert_eq!(
            variable_of(&array("0", "1", "4", "4").unwrap_err()),
            SLURM_ARRAY_TASK_ID
        );
        assert_eq!(
            variable_of(&array("1", "1", "0", "0").unwrap_err()),
            SLURM_ARRAY_TASK_COUNT
        );
        let e = array("two", "1", "4", "4").unwrap_err();
        assert_eq!(variable_of(&e), SLURM_ARRAY_TASK_ID);
        assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID = two"), "{e}");
    }
}
