//! A list of things wrong with a scenario or an edit, each naming the key,
//! and the rules a number must follow ([`Validity`]).

use std::fmt;
use std::ops::RangeInclusive;

/// What a number must be to be valid (the model's rule, not a UI range).
#[derive(Clone, Debug, PartialEq)]
pub enum Validity {
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite.
    Finite,
    /// Finite and within the range.
    Within(RangeInclusive<f64>),
}

impl Validity {
    /// Whether `value` follows the rule.
    pub fn accepts(&self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Self::Positive => value > 0.0,
                Self::NonNegative => value >= 0.0,
                Self::Finite => true,
                Self::Within(range) => range.contains(&value),
            }
    }

    /// The rule in words: "a finite number > 0".
    pub fn describe(&self) -> String {
        match self {
            Self::Positive => "a finite number > 0".to_owned(),
            Self::NonNegative => "a finite number ≥ 0".to_owned(),
            Self::Finite => "finite".to_owned(),
            Self::Within(range) => format!("in [{:e}, {}]", range.start(), range.end()),
        }
    }
}

/// One thing wrong: the key (a dotted path as written in the scenario file)
/// and a sentence with the offending value and what would be valid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// Dotted key, e.g. `params.gains.alpha` or `scene.boids[3]`.
    pub key: String,
    /// What is wrong and how to fix it.
    pub message: String,
}

impl Problem {
    /// Creates a problem.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` {}", self.key, self.message)
    }
}

/// Every problem found in one validation pass.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Problems(pub Vec<Problem>);

impl Problems {
    /// Adds a problem.
    pub fn push(&mut self, problem: Problem) {
        self.0.push(problem);
    }

    /// Whether nothing is wrong.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Adds a problem unless `value` follows `validity`; `what` names the
    /// quantity ("the maximum speed v_max").
    pub fn check(&mut self, key: &str, value: f64, validity: &Validity, what: &str) {
        if validity.accepts(value) {
            return;
        }
        let message = match validity {
            Validity::Finite => format!("is {value}; it must be finite"),
            Validity::Within(_) => format!("is {value}; {what} must lie {}", validity.describe()),
            _ => format!("is {value}; {what} must be {}", validity.describe()),
        };
        self.push(Problem::new(key, message));
    }

    /// Adds one problem for the first entry of a row-major table with
    /// `column_count` columns that does not follow `validity`, naming its boid
    /// (and column). A NaN in a table that already failed to expand is not
    /// reported twice.
    pub fn check_table(
        &mut self,
        key: &str,
        values: &[f64],
        column_count: usize,
        validity: &Validity,
        what: &str,
    ) {
        let column_count = column_count.max(1);
        let Some((index, value)) = values
            .iter()
            .enumerate()
            .find(|(_, value)| !validity.accepts(**value))
        else {
            return;
        };
        if value.is_nan() && self.mentions(key) {
            return;
        }
        let boid = index / column_count + 1;
        let location = if column_count > 1 {
            format!("boid {boid}, column {}", index % column_count + 1)
        } else {
            format!("boid {boid}")
        };
        self.push(Problem::new(
            key,
            format!(
                "is {value} for {location}; {what} must be {}",
                validity.describe()
            ),
        ));
    }

    /// Adds a problem for a single number given for every `scope` (boid,
    /// pair) that does not follow `validity`: the error names the number as
    /// written, not the first table entry it became.
    pub fn check_scalar(
        &mut self,
        key: &str,
        value: f64,
        scope: &str,
        validity: &Validity,
        what: &str,
    ) {
        if validity.accepts(value) {
            return;
        }
        self.push(Problem::new(
            key,
            format!(
                "is {value} (one value for every {scope}); {what} must be {}",
                validity.describe()
            ),
        ));
    }

    /// Whether a problem with this key is already listed.
    pub fn mentions(&self, key: &str) -> bool {
        self.0.iter().any(|problem| problem.key.starts_with(key))
    }

    /// Prefixes every key (e.g. with `params.`).
    pub fn prefixed(self, prefix: &str) -> Self {
        Self(
            self.0
                .into_iter()
                .map(|problem| Problem::new(format!("{prefix}{}", problem.key), problem.message))
                .collect(),
        )
    }

    /// `Ok(value)` when empty, else the problems.
    pub fn into_result<T>(self, value: T) -> Result<T, Self> {
        if self.is_empty() {
            Ok(value)
        } else {
            Err(self)
        }
    }
}

/// The first of `items` on one line (it alone says what is wrong), then the
/// others, one a line ("  and 2 more problems:" and "  - …" each): for
/// messages whose first line is all a status line shows.
pub fn headline<T: fmt::Display>(items: &[T], when_empty: &str) -> String {
    let Some((first, others)) = items.split_first() else {
        return when_empty.to_owned();
    };
    if others.is_empty() {
        return first.to_string();
    }
    let rest: Vec<String> = others.iter().map(|item| format!("  - {item}")).collect();
    format!(
        "{first}\n  and {} more problem{}:\n{}",
        others.len(),
        if others.len() == 1 { "" } else { "s" },
        rest.join("\n")
    )
}

impl Problems {
    /// The problems as a [`headline`].
    pub fn headline(&self) -> String {
        headline(&self.0, "nothing is wrong")
    }
}

impl fmt::Display for Problems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (index, problem) in self.0.iter().enumerate() {
            if index > 0 {
                writeln!(f)?;
            }
            write!(f, "  - {problem}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Problems {}
