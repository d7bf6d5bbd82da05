//! The effects a scene asks for. The kernel computes only these: per-pair effects select a
//! compile-time specialised pair pass (a disabled effect is not in the loop that runs), per-step
//! effects are checked once per step, outside the element loop.
//!
//! A scene asks for less than its configuration allows where a term would add nothing: the
//! contact dashpots when every division's c_en and c_es are zero, the pore dashpots when every
//! c_pn and c_ps are zero, the pore springs when the model has none
//! ([`Simulation::active_effects`](super::Simulation::active_effects)). A zero coefficient
//! then costs nothing, and the result is the same bit for bit as with the term computed.

/// Which physics a scene computes. `Effects::default()` is everything but gravity and global
/// damping, the usual EDEM fracture scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Effects {
    /// Body force -m*g on inner and anchored elements (2.2.13b). Default: off.
    pub gravity: bool,
    /// Rotation phi of the elements: integrated (2.3.1c) and in the tangential increments
    /// (2.2.4b, 2.5.3). Off: elements slide without rolling. Default: on.
    pub rotation: bool,
    /// Element dashpots c_en, c_es (2.2.5b, 2.2.9b). Default: on.
    pub contact_dashpots: bool,
    /// Tangential element springs with the Coulomb cap (2.2.9-2.2.11). Off: frictionless
    /// contacts with no tangential force. Default: on.
    pub friction: bool,
    /// Pore springs (2.4, 2.5). Off: a bonded pair interacts as a plain element contact.
    /// Default: on.
    pub pore_springs: bool,
    /// Pore dashpots c_pn, c_ps (3.1.6c, d). Default: on.
    pub pore_dashpots: bool,
    /// Global viscous damping -eta*m*v on every free element, to bring a model to rest (4.2).
    /// Default: off.
    pub global_damping: bool,
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            gravity: false,
            rotation: true,
            contact_dashpots: true,
            friction: true,
            pore_springs: true,
            pore_dashpots: true,
            global_damping: false,
        }
    }
}

impl Effects {
    /// Nothing at all: normal element springs only.
    pub const NONE: Effects = Effects {
        gravity: false,
        rotation: false,
        contact_dashpots: false,
        friction: false,
        pore_springs: false,
        pore_dashpots: false,
        global_damping: false,
    };

    /// The effects on in both.
    pub fn and(self, o: Effects) -> Effects {
        Effects {
            gravity: self.gravity && o.gravity,
            rotation: self.rotation && o.rotation,
            contact_dashpots: self.contact_dashpots && o.contact_dashpots,
            friction: self.friction && o.friction,
            pore_springs: self.pore_springs && o.pore_springs,
            pore_dashpots: self.pore_dashpots && o.pore_dashpots,
            global_damping: self.global_damping && o.global_damping,
        }
    }

    /// The effects on in either.
    pub fn or(self, o: Effects) -> Effects {
        Effects {
            gravity: self.gravity || o.gravity,
            rotation: self.rotation || o.rotation,
            contact_dashpots: self.contact_dashpots || o.contact_dashpots,
            friction: self.friction || o.friction,
            pore_springs: self.pore_springs || o.pore_springs,
            pore_dashpots: self.pore_dashpots || o.pore_dashpots,
            global_damping: self.global_damping || o.global_damping,
        }
    }

    /// Each effect by its name in pipeline files, in a fixed order.
    pub fn named(self) -> [(&'static str, bool); 7] {
        [
            ("rotation", self.rotation),
            ("friction", self.friction),
            ("contact_dashpots", self.contact_dashpots),
            ("pore_springs", self.pore_springs),
            ("pore_dashpots", self.pore_dashpots),
            ("gravity", self.gravity),
            ("global_damping", self.global_damping),
        ]
    }

    /// Every effect.
    pub const ALL: Effects = Effects {
        gravity: true,
        rotation: true,
        contact_dashpots: true,
        friction: true,
        pore_springs: true,
        pore_dashpots: true,
        global_damping: true,
    };
}
