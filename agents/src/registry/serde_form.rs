//! A [`PolicySpec`]'s form in a scenario file: an enum whose unit variants are the built-ins'
//! scenario names (`policy: MaxAge`) and whose newtype variants compose or name a learned
//! policy (`FullPowerOf(MaxAge)`, `CentroidFlightOf(Optimiser)`, `Checkpoint("dir")`, `LearnedIndex("dir")`,
//! `Shipped("name")`) — the form a derived enum of these variants would have, read and
//! written from the table.

use std::fmt;

use serde::de::{self, EnumAccess, VariantAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{BUILT_INS, PolicySpec, Registry, scenario_names};

/// The variants after the built-ins', in order.
pub(super) const COMPOSED: [&str; 5] = [
    "FullPowerOf",
    "Checkpoint",
    "LearnedIndex",
    "Shipped",
    "CentroidFlightOf",
];

/// A composed variant's index: after every built-in's.
fn composed_index(name: &str) -> u32 {
    let at = COMPOSED.iter().position(|&n| n == name).unwrap_or(0);
    (BUILT_INS.len() + at) as u32
}

impl Serialize for PolicySpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let name = "PolicySpec";
        match self {
            PolicySpec::BuiltIn(b) => {
                let index = BUILT_INS.iter().position(|e| e == *b).unwrap_or(0) as u32;
                s.serialize_unit_variant(name, index, b.scenario_name)
            }
            PolicySpec::FullPowerOf(inner) => {
                let v = "FullPowerOf";
                s.serialize_newtype_variant(name, composed_index(v), v, inner.as_ref())
            }
            PolicySpec::CentroidFlightOf(inner) => {
                let v = "CentroidFlightOf";
                s.serialize_newtype_variant(name, composed_index(v), v, inner.as_ref())
            }
            PolicySpec::Checkpoint(p) => {
                let v = "Checkpoint";
                s.serialize_newtype_variant(name, composed_index(v), v, p)
            }
            PolicySpec::LearnedIndex(p) => {
                let v = "LearnedIndex";
                s.serialize_newtype_variant(name, composed_index(v), v, p)
            }
            PolicySpec::Shipped(n) => {
                let v = "Shipped";
                s.serialize_newtype_variant(name, composed_index(v), v, n)
            }
        }
    }
}

impl<'de> Deserialize<'de> for PolicySpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<PolicySpec, D::Error> {
        d.deserialize_enum("PolicySpec", scenario_names(), SpecVisitor)
    }
}

/// Reads the variant by name: a built-in's from the table, else a composed one.
struct SpecVisitor;

impl<'de> Visitor<'de> for SpecVisitor {
    type Value = PolicySpec;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("enum PolicySpec")
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<PolicySpec, A::Error> {
        let (VariantName(name), variant) = data.variant()?;
        if let Some(b) = Registry::STANDARD.in_scenario(&name) {
            variant.unit_variant()?;
            return Ok(PolicySpec::BuiltIn(b));
        }
        match name.as_str() {
            "FullPowerOf" => Ok(PolicySpec::FullPowerOf(Box::new(
                variant.newtype_variant()?,
            ))),
            "CentroidFlightOf" => Ok(PolicySpec::CentroidFlightOf(Box::new(
                variant.newtype_variant()?,
            ))),
            "Checkpoint" => Ok(PolicySpec::Checkpoint(variant.newtype_variant()?)),
            "LearnedIndex" => Ok(PolicySpec::LearnedIndex(variant.newtype_variant()?)),
            "Shipped" => Ok(PolicySpec::Shipped(variant.newtype_variant()?)),
            other => Err(de::Error::unknown_variant(other, scenario_names())),
        }
    }
}

/// A variant's name as formats give it: an identifier (RON, JSON's key), or its index.
struct VariantName(String);

impl<'de> Deserialize<'de> for VariantName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<VariantName, D::Error> {
        d.deserialize_identifier(NameVisitor)
    }
}

/// Reads a variant's identifier.
struct NameVisitor;

impl Visitor<'_> for NameVisitor {
    type Value = VariantName;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a policy's variant name")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<VariantName, E> {
        Ok(VariantName(v.to_owned()))
    }

    fn visit_bytes<E: de::Error>(self, v: &[u8]) -> Result<VariantName, E> {
        Ok(VariantName(String::from_utf8_lossy(v).into_owned()))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<VariantName, E> {
        let names = scenario_names();
        usize::try_from(v)
            .ok()
            .and_then(|i| names.get(i))
            .map(|n| VariantName((*n).to_owned()))
            .ok_or_else(|| E::invalid_value(de::Unexpected::Unsigned(v), &self))
    }
}
