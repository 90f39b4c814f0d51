//! The library's error: a type a program can match on ([`Error`]'s kinds), carrying the
//! message a person reads (the file, what is wrong, what to do). The `fbm` binary turns it
//! into its own report (`anyhow`); the Python package into `fbm.FbmError`.
//!
//! An error's `Display` is the whole message, contexts first, joined by `: ` (what `fbm`
//! prints after `error: `); [`Error::root`] is the kind under every context.

use std::fmt::Display;

/// What the library's functions return.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Every error the library returns, by what went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The operating system refused a read or a write (the path is in the context).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A JSON document (a model, a truth file, parameters) did not parse.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A file is not what its format says: empty, truncated, damaged or of another kind.
    #[error("{0}")]
    Format(String),
    /// What was asked does not fit the data: a selection that matches nothing, recordings
    /// that cannot be pooled, a parameter out of its range, a model of another recording.
    #[error("{0}")]
    Input(String),
    /// The device, its link or the emulator running it failed or disagreed with the host.
    #[error("{0}")]
    Device(String),
    /// The core refused the input (its typed reason).
    #[error(transparent)]
    Core(#[from] fbm_nostd::error::Error),
    /// An error of a library fbm uses (number parsing, CSV, text formatting).
    #[error(transparent)]
    Other(Box<dyn std::error::Error + Send + Sync + 'static>),
    /// Another error, with what the library was doing when it happened.
    #[error("{context}: {cause}")]
    Context {
        /// What was being done, usually naming the file.
        context: String,
        /// What went wrong.
        cause: Box<Error>,
    },
}

impl Error {
    /// A [`Error::Format`] error with this message.
    pub fn format(msg: impl Display) -> Self {
        Self::Format(msg.to_string())
    }

    /// An [`Error::Input`] error with this message.
    pub fn input(msg: impl Display) -> Self {
        Self::Input(msg.to_string())
    }

    /// A [`Error::Device`] error with this message.
    pub fn device(msg: impl Display) -> Self {
        Self::Device(msg.to_string())
    }

    /// The innermost error of the chain: what went wrong under every context.
    pub fn root(&self) -> &Error {
        match self {
            Self::Context { cause, .. } => cause.root(),
            e => e,
        }
    }
}

/// Errors of other libraries, kept whole as [`Error::Other`].
macro_rules! other_from {
    ($($t:ty),+) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Self::Other(Box::new(e))
            }
        }
    )+};
}

other_from!(
    std::fmt::Error,
    std::num::ParseFloatError,
    std::num::ParseIntError,
    std::num::TryFromIntError,
    std::string::FromUtf8Error,
    csv::Error,
    csv::IntoInnerError<csv::Writer<Vec<u8>>>
);

/// `context` and `with_context` on results, as `anyhow`'s `Context` offers them.
pub trait Context<T> {
    /// Wraps the error with `context`.
    fn context(self, context: impl Display) -> Result<T>;
    /// Wraps the error with the context `f` makes (only on error).
    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context(self, context: impl Display) -> Result<T> {
        self.map_err(|e| Error::Context {
            context: context.to_string(),
            cause: Box::new(e.into()),
        })
    }

    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| Error::Context {
            context: f().to_string(),
            cause: Box::new(e.into()),
        })
    }
}

impl<T> Context<T> for Option<T> {
    /// A missing value is an [`Error::Input`] saying `context`.
    fn context(self, context: impl Display) -> Result<T> {
        self.ok_or_else(|| Error::Input(context.to_string()))
    }

    fn with_context<C: Display>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.ok_or_else(|| Error::Input(f().to_string()))
    }
}

/// Returns early with an [`Error::Input`] (or, with a kind first, that kind) made by
/// `format!`: `bail!("…")`, `bail!(Format, "…")`.
#[macro_export]
macro_rules! bail {
    ($($t:tt)+) => {
        return Err($crate::err!($($t)+))
    };
}

/// An [`Error`] made by `format!`, of the kind named first or [`Error::Input`]:
/// `err!("…")`, `err!(Format, "…")`.
#[macro_export]
macro_rules! err {
    (Format, $($t:tt)+) => {
        $crate::error::Error::Format(format!($($t)+))
    };
    (Device, $($t:tt)+) => {
        $crate::error::Error::Device(format!($($t)+))
    };
    ($($t:tt)+) => {
        $crate::error::Error::Input(format!($($t)+))
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_reads_as_the_command_prints_it() {
        let inner: Result<()> = Err(std::io::Error::other("disk full").into());
        let err = inner
            .context("out.json: cannot write the file")
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "out.json: cannot write the file: disk full"
        );
        assert!(matches!(err.root(), Error::Io(_)));
    }

    #[test]
    fn bail_makes_the_kind_asked() {
        fn f(k: u8) -> Result<()> {
            match k {
                0 => bail!("no marker matches `{}`", "X*"),
                1 => bail!(Format, "empty file"),
                _ => bail!(Device, "no answer"),
            }
        }
        assert!(matches!(f(0), Err(Error::Input(m)) if m == "no marker matches `X*`"));
        assert!(matches!(f(1), Err(Error::Format(_))));
        assert!(matches!(f(2), Err(Error::Device(_))));
    }
}
