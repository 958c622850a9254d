//! Identities: the enums that name things (tasks, methods, losses, experiment sets, scales),
//! each variant with exactly one name. [`identity!`] declares such an enum; its serde name,
//! [`Identity::as_str`], `Display` and `FromStr` are all the one literal written beside the
//! variant, so a name can never be spelled two ways. The command line builds its value
//! parsers from [`Identity::all`] (`cli`), so the library needs no clap.

/// A fieldless enum whose variants each have one name.
pub trait Identity: Copy + Eq + Send + Sync + 'static {
    /// What the enum names, for errors (`"task"`, `"method"`).
    const KIND: &'static str;
    /// Every variant, in declaration order.
    fn all() -> &'static [Self];
    /// The variant's name: its serde name, as in configs, frames and file names.
    fn as_str(self) -> &'static str;
}

/// A name that is none of an [`Identity`]'s.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("'{value}' is not a {kind}: expected one of {}", .expected.join(", "))]
pub struct UnknownName {
    /// What was being named.
    pub kind: &'static str,
    /// The name given.
    pub value: String,
    /// The names there are.
    pub expected: Vec<&'static str>,
}

/// Parses `s` as one of `T`'s names.
///
/// # Errors
/// [`UnknownName`], listing the names there are.
pub fn parse<T: Identity>(s: &str) -> Result<T, UnknownName> {
    T::all().iter().copied().find(|v| v.as_str() == s).ok_or_else(|| UnknownName {
        kind: T::KIND,
        value: s.to_string(),
        expected: T::all().iter().map(|v| v.as_str()).collect(),
    })
}

/// Declares an [`Identity`]: `identity! { /// doc  pub enum Name: "kind" { /// doc  A = "a", … } }`.
/// Adds `Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize`, a `const ALL` array,
/// an inherent `as_str`, `Display` and `FromStr`; further derives (`Default`) go on top as usual.
macro_rules! identity {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident: $kind:literal {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        $vis enum $name {
            $( $(#[$vmeta])* #[serde(rename = $text)] $variant ),+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($text),+].len()] = [$($name::$variant),+];

            /// The variant's one name (its serde name).
            pub const fn as_str(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }
        }

        impl $crate::ident::Identity for $name {
            const KIND: &'static str = $kind;
            fn all() -> &'static [Self] {
                &Self::ALL
            }
            fn as_str(self) -> &'static str {
                $name::as_str(self)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::ident::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $crate::ident::parse(s)
            }
        }
    };
}
pub(crate) use identity;

#[cfg(test)]
mod tests {
    identity! {
        /// A test identity.
        #[derive(Default)]
        pub enum Colour: "colour" {
            #[default]
            Red = "red",
            DeepBlue = "deep-blue",
        }
    }

    #[test]
    fn one_name_serves_serde_as_str_display_and_parse() {
        assert_eq!(Colour::ALL, [Colour::Red, Colour::DeepBlue]);
        for c in Colour::ALL {
            assert_eq!(serde_json::to_string(&c).unwrap(), format!("\"{}\"", c.as_str()));
            assert_eq!(c.to_string(), c.as_str());
            assert_eq!(c.as_str().parse::<Colour>().unwrap(), c);
        }
        assert_eq!(Colour::default(), Colour::Red);
        let err = "blue".parse::<Colour>().unwrap_err();
        assert_eq!(err.to_string(), "'blue' is not a colour: expected one of red, deep-blue");
    }
}
