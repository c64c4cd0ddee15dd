//! [`Named`]: a settings enum with one name table, the names that flags,
//! mission files, Python keywords and sweep manifests write.

/// A settings enum with one name table: `ALL` lists every value in the
/// order messages list them, and [`Named::name`] names each; parsing, the
/// list of allowed names and the messages that quote it are derived from
/// these two, so a new value is added in one place.
///
/// ```
/// use rcp_metrics::Named;
///
/// #[derive(Debug, Clone, Copy, PartialEq)]
/// enum Start {
///     On,
///     Stationary,
/// }
///
/// impl Named for Start {
///     const ALL: &'static [Self] = &[Self::On, Self::Stationary];
///
///     fn name(self) -> &'static str {
///         match self {
///             Self::On => "on",
///             Self::Stationary => "stationary",
///         }
///     }
/// }
///
/// assert_eq!(Start::from_name("stationary"), Some(Start::Stationary));
/// assert_eq!(Start::from_name("off"), None);
/// assert_eq!(Start::allowed(), "on, stationary");
/// ```
pub trait Named: Copy + 'static {
    /// Every value, in the order the names are listed.
    const ALL: &'static [Self];

    /// The value's name (`"remote-pilot"`).
    fn name(self) -> &'static str;

    /// The value named `name` (exactly as [`Named::name`] writes it).
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == name)
    }

    /// Every name, in order.
    #[must_use]
    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|v| v.name()).collect()
    }

    /// The names as one string for messages: `"a, b, c"`.
    #[must_use]
    fn allowed() -> String {
        Self::names().join(", ")
    }
}
