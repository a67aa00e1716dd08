//! One value per joint in a plan sample, stored inline: a plan holds six of these per
//! sample, and as `Vec`s they were 57 000 allocations (and as many frees) per demo-wall plan.
//! Serialised as a plain JSON array, exactly like the `Vec<f64>` it replaces.

use std::fmt;
use std::ops::{Deref, DerefMut};

use kinematics::MAX_DOF;
use serde::de::{Error as _, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Up to [`MAX_DOF`] values, one per joint.
#[derive(Clone, Copy)]
pub struct JointValues {
    values: [f64; MAX_DOF],
    len: usize,
}

impl JointValues {
    /// The first `len` values of `v` (`len` ≤ [`MAX_DOF`]).
    pub fn from_vector(v: &kinematics::JointVector, len: usize) -> Self {
        let mut values = [0.0; MAX_DOF];
        values[..len].copy_from_slice(&v.as_slice()[..len]);
        JointValues { values, len }
    }

    /// The values of `v`; `None` past [`MAX_DOF`].
    pub fn from_slice(v: &[f64]) -> Option<Self> {
        let mut values = [0.0; MAX_DOF];
        values.get_mut(..v.len())?.copy_from_slice(v);
        Some(JointValues {
            values,
            len: v.len(),
        })
    }
}

impl Default for JointValues {
    fn default() -> Self {
        JointValues {
            values: [0.0; MAX_DOF],
            len: 0,
        }
    }
}

impl Deref for JointValues {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

impl DerefMut for JointValues {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values[..self.len]
    }
}

impl<'a> IntoIterator for &'a JointValues {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a> IntoIterator for &'a mut JointValues {
    type Item = &'a mut f64;
    type IntoIter = std::slice::IterMut<'a, f64>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

impl PartialEq for JointValues {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl fmt::Debug for JointValues {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl Serialize for JointValues {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

impl<'de> Deserialize<'de> for JointValues {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Values;
        impl<'de> Visitor<'de> for Values {
            type Value = JointValues;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of at most {MAX_DOF} numbers, one per joint")
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<JointValues, A::Error> {
                let mut out = JointValues::default();
                while let Some(v) = seq.next_element::<f64>()? {
                    if out.len == MAX_DOF {
                        return Err(A::Error::invalid_length(MAX_DOF + 1, &self));
                    }
                    out.values[out.len] = v;
                    out.len += 1;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(Values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_as_a_plain_array() {
        let v = JointValues::from_slice(&[0.5, -1.25, 3.0]).unwrap();
        let text = serde_json::to_string(&v).unwrap();
        assert_eq!(text, "[0.5,-1.25,3.0]");
        let back: JointValues = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
        assert_eq!(&*back, &[0.5, -1.25, 3.0]);
    }

    #[test]
    fn more_values_than_joints_is_an_error() {
        let text = format!("{:?}", vec![0.0; MAX_DOF + 1]);
        let e = serde_json::from_str::<JointValues>(&text).unwrap_err();
        assert!(e.to_string().contains("one per joint"), "{e}");
        assert!(JointValues::from_slice(&[0.0; MAX_DOF + 1]).is_none());
    }
}
