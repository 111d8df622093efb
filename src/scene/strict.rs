//! Strict reading of the scene's fixed-length vectors, and parse messages
//! that say what a key takes.
//!
//! serde reads `[f64; 3]` from the first three items of a list and ignores
//! the rest, so `position = [0, 0, 1, "junk"]` would pass: [`array`] and
//! [`arrays`] refuse any list whose length is not exactly N. serde's
//! messages for untagged enums ("data did not match any variant of untagged
//! enum StrengthSpec") name a Rust type: [`explain`] replaces them with the
//! forms the key takes.

use crate::error::SceneError;
use serde::de::{Deserialize, Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

struct Exact<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for Exact<T, N> {
    type Value = [T; N];

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of exactly {N} items")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut items = Vec::with_capacity(N);
        while items.len() < N {
            match seq.next_element()? {
                Some(x) => items.push(x),
                None => return Err(A::Error::invalid_length(items.len(), &self)),
            }
        }
        let mut extra = 0;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(A::Error::invalid_length(N + extra, &self));
        }
        items
            .try_into()
            .map_err(|_| A::Error::custom("internal: length checked above"))
    }
}

/// Deserializes `[T; N]` from a list of exactly N items.
pub fn array<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(d: D) -> Result<[T; N], D::Error> {
    d.deserialize_seq(Exact::<T, N>(PhantomData))
}

/// An item of a list read by [`array`].
struct Item<T, const N: usize>([T; N]);

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Item<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array(d).map(Item)
    }
}

/// Deserializes `Vec<[T; N]>`, each item a list of exactly N items.
pub fn arrays<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(d: D) -> Result<Vec<[T; N]>, D::Error> {
    let items: Vec<Item<T, N>> = Vec::deserialize(d)?;
    Ok(items.into_iter().map(|i| i.0).collect())
}

/// What each untagged key of the scene takes, by the Rust type serde names.
const FORMS: &[(&str, &str)] = &[
    (
        "StrengthSpec",
        "a strength is a number (Pa) or a normal distribution drawn per bond, \
         { mean = <Pa>, std = <Pa> } with both keys and no other",
    ),
    (
        "TimeStepSpec",
        "simulation.time_step is a number of seconds or \"auto\"",
    ),
    (
        "PerMaterial",
        "a YADE material value is one value for both materials, or a list of two \
         [first, second] in the order of `materials`",
    ),
    (
        "DofSpec",
        "degrees of freedom are \"all\", \"none\" or a list of \"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\"",
    ),
    (
        "PairsSpec",
        "output.pairs is \"all\", \"bonds\", \"none\" or a list of [id_a, id_b] pairs",
    ),
    (
        "ParticlesSpec",
        "output.particles is \"all\", \"none\" or a list of particle ids",
    ),
];

/// The strength keys of each bond law, where a [`super::StrengthSpec`] is
/// read.
const STRENGTH_KEYS: &[&str] = &["tensile_strength", "shear_strength", "cohesion"];

/// Whether `v` has one of the forms of a strength.
fn is_strength(v: &toml::Value) -> bool {
    let number = |v: &toml::Value| v.is_float() || v.is_integer();
    number(v)
        || v.as_table()
            .is_some_and(|t| t.len() == 2 && ["mean", "std"].iter().all(|k| t.get(*k).is_some_and(number)))
}

/// The first strength key of `text` that has neither form, if any (serde
/// reads a bond law whole, so its message cannot say which key it was).
fn bad_strength(text: &str) -> Option<String> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let laws = doc.get("bond_law")?.as_array()?;
    laws.iter().enumerate().find_map(|(i, law)| {
        STRENGTH_KEYS.iter().find_map(|k| {
            law.get(*k)
                .filter(|v| !is_strength(v))
                .map(|_| format!("bond_law[{i}].{k}"))
        })
    })
}

/// The error of a scene that did not parse: serde's message, with "did not
/// match any variant of untagged enum X" replaced by the forms the key
/// takes (the line shown above it is kept), and the strength key named.
pub fn explain(message: String, text: &str) -> SceneError {
    const UNTAGGED: &str = "data did not match any variant of untagged enum ";
    let Some(at) = message.find(UNTAGGED) else {
        return SceneError::new("", message);
    };
    let rest = &message[at + UNTAGGED.len()..];
    let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
    let Some((_, forms)) = FORMS.iter().find(|(n, _)| *n == name) else {
        return SceneError::new("", message);
    };
    let field = if name == "StrengthSpec" {
        bad_strength(text).unwrap_or_default()
    } else {
        String::new()
    };
    SceneError::new(field, format!("{}{forms}{}", &message[..at], &rest[name.len()..]))
}
