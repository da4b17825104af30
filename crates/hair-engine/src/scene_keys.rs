//! The scene file's word-valued keys as types: each is a closed set, parsed from the word the
//! file spells, with an error that names the key and every allowed word.

use serde::Deserialize;

/// Declares a scene enum: its variants with the file's word for each, `ALL`, `name()`,
/// `Display`, `FromStr` and a serde `try_from = "String"` whose error names the key.
macro_rules! scene_enum {
    (
        $(#[$meta:meta])*
        $name:ident, key = $key:literal, {
            $( $(#[$vmeta:meta])* $variant:ident = $word:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
        #[serde(try_from = "String")]
        pub enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Every value, in the order the docs list them.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];
            /// The scene file's key.
            pub const KEY: &'static str = $key;

            /// The word the scene file uses.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $word),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(word: &str) -> Result<Self, String> {
                Self::ALL.iter().copied().find(|v| v.name() == word).ok_or_else(|| {
                    let words: Vec<String> = Self::ALL.iter().map(|v| format!("\"{}\"", v.name())).collect();
                    format!("{} must be one of {}, got {word:?}", Self::KEY, words.join(", "))
                })
            }
        }

        impl TryFrom<String> for $name {
            type Error = String;
            fn try_from(word: String) -> Result<Self, String> {
                word.parse()
            }
        }
    };
}

scene_enum! {
    /// `material.lut_axes`: how the lookup tables are indexed.
    LutAxes, key = "material.lut_axes", {
        /// The seed's sines of the angles.
        Sine = "sine",
        /// The angles themselves.
        Angle = "angle",
    }
}

scene_enum! {
    /// `material.shading`: how the hair is shaded.
    Shading, key = "material.shading", {
        /// The factored Marschner lookup tables (the seed).
        Lut = "lut",
        /// The full model per pixel (for error and cost measurements).
        Analytic = "analytic",
    }
}

scene_enum! {
    /// `render.path`: how the main pass draws the hair.
    RenderPath, key = "render.path", {
        /// The default: "kbuffer" with the compute rasterizer where the device has 64-bit
        /// atomics and room for the slots at the render size, "forward" where it does not
        /// (`renderer::resolved_path`).
        Auto = "auto",
        /// Every fragment shaded, blended unsorted in draw order (the baseline).
        Forward = "forward",
        /// Shaded once per render vertex, every fragment listed per pixel, the K nearest
        /// composited in depth order and the rest approximated (`hair_render::resolve`).
        Resolve = "resolve",
        /// The resolve path's colours blended unsorted in draw order: what the sort changes
        /// (a measurement baseline).
        VertexUnsorted = "vertex-unsorted",
        /// Shaded once per render vertex, the K nearest fragments of each pixel kept sorted by
        /// 64-bit atomics and the rest blended order-independently: a fixed resolve cost per
        /// pixel (`hair_render::kbuffer`; needs 64-bit storage-buffer atomics).
        KBuffer = "kbuffer",
    }
}

scene_enum! {
    /// `render.raster`: who rasterizes the hair lines of the k-buffer path.
    RasterKey, key = "render.raster", {
        /// The device's line rasterizer.
        Hardware = "hardware",
        /// A compute pass stepping each segment pixel by pixel
        /// (`hair_render::kbuffer_raster`): the thin lines' cost spread over every core.
        Compute = "compute",
        /// The same, each fragment shared between the two pixels its line passes between,
        /// weighted by distance (Wu's antialiased lines): twice the fragments, the strand's
        /// position resolved to a fraction of a pixel.
        ComputeAa = "compute-aa",
    }
}

impl PlaneMethod {
    /// Whether the planes are a density volume's (built by compute, up to 256 slabs).
    pub const fn is_volume(self) -> bool {
        matches!(self, Self::Volume | Self::DeepVolume)
    }
}

scene_enum! {
    /// `shadows.method`: where the opacity maps' planes sit.
    PlaneMethod, key = "shadows.method", {
        /// The seed's planes, spread through the hair's bounding sphere.
        Uniform = "uniform",
        /// Deep opacity maps: from the first hair depth in each texel.
        Deep = "deep",
        /// A light-space density volume splatted by compute: the seed's uniform planes, built
        /// from the segments instead of rasterised lines, up to 256 of them.
        Volume = "volume",
        /// The density volume with deep opacity maps' placement: per texel the slabs start at
        /// the first hair depth (`deep_span` deep in all).
        DeepVolume = "deep-volume",
    }
}

scene_enum! {
    /// `sim.bend`: the local bending term that keeps each strand's rest shape (curls, spikes).
    BendKey, key = "sim.bend", {
        /// None: the global shape force alone holds the style.
        Off = "off",
        /// XPBD on TressFX's rest-frame vectors, the parent held: the same shape at any substep
        /// count.
        Xpbd = "xpbd",
        /// TressFX's local shape constraint, a fixed blend per step (kept for comparison).
        TressFx = "tressfx",
    }
}

impl From<BendKey> for hair_sim::BendModel {
    fn from(k: BendKey) -> Self {
        match k {
            BendKey::Off => Self::Off,
            BendKey::Xpbd => Self::Xpbd,
            BendKey::TressFx => Self::TressFx,
        }
    }
}

scene_enum! {
    /// `groom.source`: where the guides come from.
    GroomSourceKind, key = "groom.source", {
        /// Grown on the project's head.
        Generated = "generated",
        /// A TressFX 4 `.tfx` file (`groom.tfx`).
        Tfx = "tfx",
        /// A Cem Yuksel `.hair` file (`groom.hair`).
        Hair = "hair",
    }
}

scene_enum! {
    /// `head.up`: the asset's up axis.
    UpAxisKey, key = "head.up", {
        /// Y up.
        Y = "y",
        /// Z up.
        Z = "z",
    }
}

scene_enum! {
    /// `motion.preset`: how the head moves.
    MotionPreset, key = "motion.preset", {
        /// Still.
        None = "none",
        /// Side to side.
        Shake = "shake",
        /// Up and down.
        Nod = "nod",
        /// A run forward and a stop.
        Dash = "dash",
        /// A turn about the vertical.
        Spin = "spin",
        /// Still head, wind blowing.
        Wind = "wind",
        /// The hair falls from its rest pose onto the still head.
        Drape = "drape",
    }
}

impl From<UpAxisKey> for hair_geom::groom_transform::UpAxis {
    fn from(k: UpAxisKey) -> Self {
        match k {
            UpAxisKey::Y => Self::Y,
            UpAxisKey::Z => Self::Z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_word_round_trips_and_a_bad_one_names_the_key_and_the_words() {
        for v in MotionPreset::ALL {
            assert_eq!(v.name().parse::<MotionPreset>(), Ok(*v));
        }
        for v in PlaneMethod::ALL {
            assert_eq!(v.to_string().parse::<PlaneMethod>(), Ok(*v));
        }
        let err = "fbx".parse::<GroomSourceKind>().unwrap_err();
        assert!(
            err.contains("groom.source") && err.contains("\"tfx\"") && err.contains("\"fbx\""),
            "{err}"
        );
    }
}

scene_enum! {
    /// `head.shading`: how the character's surfaces are shaded.
    SurfaceShadingKey, key = "head.shading", {
        /// Skin as skin (pre-integrated scattering, two specular lobes) and eyes as eyes: the
        /// default.
        Skin = "skin",
        /// Every surface Lambert with its colour map: what the path tracer renders, for
        /// comparing the two.
        Lambert = "lambert",
    }
}

scene_enum! {
    /// `[[head.parts]] kind`: a part's shading model.
    SurfaceKindKey, key = "head.parts.kind", {
        /// Skin.
        Skin = "skin",
        /// An eyeball.
        Eye = "eye",
    }
}
