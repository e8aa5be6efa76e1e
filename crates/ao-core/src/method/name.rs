//! The estimators by name: the [`Method`] enum with each one's spelling, label and hint. It sits below
//! the parameters (whose `method` field holds one) and the descriptors (which name the parameters'
//! fields), so that neither imports the other; everything else about a method is in its descriptor.

use crate::params::field::{choice_field, Choice, ChoiceField};

/// Which obscurance estimator the estimate pass runs. Every one reads the same G-buffer (guard band
/// included), writes the same texel, and is reconstructed by the same filter and upsample. Each is
/// described by its module's `SPEC` ([`Method::spec`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// See [`crate::method::alchemy`].
    #[default]
    Alchemy,
    /// See [`crate::method::vo`].
    Vo,
    /// See [`crate::method::hbao`].
    Hbao,
    /// See [`crate::method::gtao`].
    Gtao,
}

impl Method {
    /// Every method, in the order menus and reports list them.
    pub const ALL: [Method; 4] = [Method::Alchemy, Method::Vo, Method::Hbao, Method::Gtao];

    /// The short label a button shows ("VO").
    pub fn label(self) -> &'static str {
        self.choice().label
    }

    /// The methods' spellings, for help texts and errors: "alchemy, vo, hbao, gtao".
    pub fn names() -> String {
        Method::ALL.iter().map(|m| m.as_str()).collect::<Vec<_>>().join(", ")
    }
}

impl ChoiceField for Method {
    const ALL: &'static [Self] = &Method::ALL;
    const CHOICES: &'static [Choice] = &[
        Choice { name: "alchemy", label: "Alchemy", hint: "Alchemy AO (McGuire et al. 2011): the estimator this tool is about" },
        Choice { name: "vo", label: "VO", hint: "Volumetric Obscurance (Loos and Sloan 2010): free share of a sphere's volume, from line samples" },
        Choice {
            name: "hbao",
            label: "HBAO",
            hint: "Horizon-based AO (Bavoil and Sainz 2008): horizon angles above the plane facing the eye, attenuated with distance",
        },
        Choice { name: "gtao", label: "GTAO", hint: "Ground-truth AO (Jimenez et al. 2016): two horizons per slice, cosine-weighted visible arc" },
    ];
}

choice_field!(Method, "method");
