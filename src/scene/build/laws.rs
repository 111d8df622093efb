//! The law table: which contact law and which bond law act between each
//! pair of materials, built from `[[contact_law]]` and `[[bond_law]]`, and
//! the checks that span both (every pair that can meet has a contact law,
//! a YADE law has YADE's geometry).

use super::checks::R;
use super::materials::Materials;
use super::{bond_laws, contact_laws};
use crate::engine::MaterialPairs;
use crate::laws::{BondModel, ContactModel};
use crate::model::{Material, Particles, Wall};
use crate::scene::spec::{Scene, StrengthSpec};

/// The tensile and shear strengths (or cohesion) a bond law's bonds draw.
pub(super) type Strengths = (StrengthSpec, StrengthSpec);

/// The laws of a scene and the table that assigns them to pairs of
/// materials.
pub(super) struct Laws {
    /// The law of each pair of materials.
    pub(super) table: MaterialPairs,
    /// The contact laws the table refers to.
    pub(super) contact: Vec<ContactModel>,
    /// The bond laws the table refers to.
    pub(super) bond: Vec<BondModel>,
    /// Per bond law: the tensile and shear strengths its bonds draw.
    pub(super) strengths: Vec<Strengths>,
}

/// Builds every law and the law table (the particles and walls say which
/// pairs of materials can meet).
pub(super) fn law_table(
    scene: &Scene,
    mats: &Materials,
    materials: &[Material],
    particles: &Particles,
    walls: &[Wall],
) -> R<Laws> {
    let n_mat = materials.len();
    let mut table = MaterialPairs {
        count: n_mat,
        contact: vec![None; n_mat * n_mat],
        bond: vec![None; n_mat * n_mat],
    };
    // The first YADE law, named if the increment geometry does not suit it.
    let mut yade_law: Option<String> = None;
    let (contact, contact_given) = contact_laws::contact_laws(&scene.contact_law, mats, &mut table, &mut yade_law)?;
    contact_laws::lammps_granular_between_particles_only(&contact, &table, materials, walls)?;
    contact_laws::every_meeting_has_a_contact_law(&contact_given, materials, particles, walls)?;
    let (bond, strengths) = bond_laws::bond_laws(&scene.bond_law, mats, &mut table, &mut yade_law)?;
    bond_laws::yade_laws_have_yade_geometry(&yade_law, scene.simulation.increment_geometry)?;
    Ok(Laws {
        table,
        contact,
        bond,
        strengths,
    })
}
