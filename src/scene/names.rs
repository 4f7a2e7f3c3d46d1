//! The names the XML spells for a `type=` or a child element, each standing for one value
//! of an enum: the loader matches the value, so the compiler checks that every name it
//! accepts is handled (no string match with a fallback arm).

/// A value named in the XML by one of [`Names::NAMES`] (matched case-insensitively).
pub trait Names: Copy + PartialEq + 'static {
    /// Each name with its value, in the order error messages list them.
    const NAMES: &'static [(&'static str, Self)];
    /// Every value, in the same order.
    const ALL: &'static [Self];

    /// The name of `self` as the format spells it.
    fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, v)| *v == self).map(|(n, _)| *n).expect("every value has a name")
    }

    /// Every name, in order (for error messages).
    fn names() -> Vec<&'static str> {
        Self::NAMES.iter().map(|(n, _)| *n).collect()
    }

    /// The value named `word` (any case), if one is.
    fn named(word: &str) -> Option<Self> {
        Self::NAMES.iter().find(|(n, _)| n.eq_ignore_ascii_case(word)).map(|(_, v)| *v)
    }
}

/// Declares an enum of names and its table: `enum Kind { Variant = "xmlName", … }`.
macro_rules! names {
    ($(#[$meta:meta])* enum $name:ident { $($variant:ident = $xml:literal),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub(super) enum $name {
            $($variant),*
        }

        impl $crate::scene::names::Names for $name {
            const NAMES: &'static [(&'static str, $name)] = &[$(($xml, $name::$variant)),*];
            const ALL: &'static [$name] = &[$($name::$variant),*];
        }
    };
}
pub(super) use names;
