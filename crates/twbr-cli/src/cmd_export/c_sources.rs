//! The generated C library of each model (`crates/twbr-model/c/twbr_<model>.{h,c}`),
//! embedded in the binary so that `twbr export fmu` needs no source tree.
//!
//! `segmented_twbr_n32` (8 MB of C, behind twbr-model's feature `segments-32`) is not
//! embedded; a test checks that every other model of `twbr_model::MODELS` is.

macro_rules! c_libraries {
    ($($name:literal),* $(,)?) => {
        &[$((
            $name,
            include_str!(concat!("../../../twbr-model/c/twbr_", $name, ".h")),
            include_str!(concat!("../../../twbr-model/c/twbr_", $name, ".c")),
        )),*]
    };
}

/// (model, header, source) of every embedded C library.
const C_LIBRARIES: &[(&str, &str, &str)] = c_libraries![
    "double_pendulum",
    "flexible_twbr",
    "flexible_twbr_rolling",
    "rigid_twbr",
    "rolling_disc",
    "segmented_twbr_n1",
    "segmented_twbr_n2",
    "segmented_twbr_n4",
    "segmented_twbr_n8",
    "segmented_twbr_n16",
];

/// The header and source of `model`'s C library, if embedded.
pub fn c_library(model: &str) -> Option<(&'static str, &'static str)> {
    C_LIBRARIES
        .iter()
        .find(|(name, _, _)| *name == model)
        .map(|(_, h, c)| (*h, *c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_but_n32_has_its_c_library() {
        for m in twbr_model::MODELS {
            let name = m.info().name;
            if name == "segmented_twbr_n32" {
                continue;
            }
            let (h, c) = c_library(name).unwrap_or_else(|| panic!("{name}: no C library"));
            let guard = format!("TWBR_{}_H", name.to_uppercase());
            assert!(h.contains(&guard), "{name}: header without {guard}");
            assert!(c.contains(&format!("twbr_{name}_state_derivative(")));
        }
    }
}
