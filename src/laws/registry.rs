//! The registry: every law a scene may name, one line each. The macro makes
//! the enums the scene builder fills in ([`ContactModel`], [`BondModel`])
//! and their one dispatch, [`ContactModel::visit`] and [`BondModel::visit`],
//! which hands the concrete law type to a generic visitor (the engine uses
//! it once, to make each law's group); nothing else matches on a law.
//!
//! To add a law: write its file (a type implementing [`ContactLaw`] or
//! [`BondLaw`], with its typed state), declare the module in `laws/mod.rs`,
//! and add its line below.

use super::*;

/// A generic computation on a contact law, run by [`ContactModel::visit`]
/// with the law's concrete type.
pub trait ContactVisitor {
    /// What the visit returns.
    type Output;
    /// Runs on the law `law`.
    fn visit<L: ContactLaw>(self, law: &L) -> Self::Output;
}

/// A generic computation on a bond law, run by [`BondModel::visit`].
pub trait BondVisitor {
    /// What the visit returns.
    type Output;
    /// Runs on the law `law`.
    fn visit<B: BondLaw>(self, law: &B) -> Self::Output;
}

macro_rules! registry {
    ($(#[$cm:meta])* enum $cname:ident : $ctrait:ident, $cvis:ident { $($(#[$cvm:meta])* $cv:ident($ct:ty),)* }
     $(#[$bm:meta])* enum $bname:ident : $btrait:ident, $bvis:ident { $($(#[$bvm:meta])* $bv:ident($bt:ty),)* }) => {
        $(#[$cm])*
        #[derive(Clone, Debug, PartialEq)]
        pub enum $cname { $($(#[$cvm])* $cv($ct),)* }
        impl $cname {
            /// Runs `visitor` with the law's concrete type.
            pub fn visit<V: $cvis>(&self, visitor: V) -> V::Output {
                match self { $($cname::$cv(l) => visitor.visit(l),)* }
            }
            /// Name of the law.
            pub fn name(&self) -> &'static str {
                match self { $($cname::$cv(_) => <$ct as $ctrait>::NAME,)* }
            }
        }
        $(impl From<$ct> for $cname { fn from(l: $ct) -> Self { $cname::$cv(l) } })*

        $(#[$bm])*
        #[derive(Clone, Debug, PartialEq)]
        pub enum $bname { $($(#[$bvm])* $bv($bt),)* }
        impl $bname {
            /// Runs `visitor` with the law's concrete type.
            pub fn visit<V: $bvis>(&self, visitor: V) -> V::Output {
                match self { $($bname::$bv(l) => visitor.visit(l),)* }
            }
            /// Name of the law.
            pub fn name(&self) -> &'static str {
                match self { $($bname::$bv(_) => <$bt as $btrait>::NAME,)* }
            }
        }
        $(impl From<$bt> for $bname { fn from(l: $bt) -> Self { $bname::$bv(l) } })*
    };
}

registry! {
    /// The frictional contact laws a scene may name.
    enum ContactModel: ContactLaw, ContactVisitor {
        /// PFC linear model, section 1 of bond-laws.md.
        Linear(Linear),
        /// LIGGGHTS 3.8.0 hooke with tangential history (and sjkr cohesion).
        LiggghtsHooke(LiggghtsHooke),
        /// LIGGGHTS 3.8.0 hertz with tangential history (and sjkr cohesion).
        LiggghtsHertz(LiggghtsHertz),
        /// YADE 2023.02a FrictMat, CundallStrack.
        YadeFrict(YadeFrict),
        /// YADE 2023.02a JCFpm, the frictional (never cohesive) interaction.
        YadeJcfpm(YadeJcfpm),
        /// LAMMPS (22 Jul 2025) `pair_style granular`.
        LammpsGranular(LammpsGranular),
        /// LAMMPS (22 Jul 2025) classic `pair_style gran/hooke`.
        LammpsGranHooke(LammpsGranHooke),
        /// LAMMPS (22 Jul 2025) classic `pair_style gran/hooke/history`.
        LammpsGranHookeHistory(LammpsGranHookeHistory),
        /// LAMMPS (22 Jul 2025) classic `pair_style gran/hertz/history`.
        LammpsGranHertzHistory(LammpsGranHertzHistory),
    }
    /// The bond laws a scene may name.
    enum BondModel: BondLaw, BondVisitor {
        /// Potyondy & Cundall (2004) parallel bond.
        ParallelBond(ParallelBond),
        /// Ding & Zhang (2014) bond: moment contribution and Mohr-Coulomb.
        DingZhang(DingZhang),
        /// YADE 2023.02a CohFrictMat bond, CohesionMoment.
        YadeCohFrict(YadeCohFrict),
        /// YADE 2023.02a JCFpm bond.
        YadeJcfpm(YadeJcfpmBond),
        /// LAMMPS (22 Jul 2025) `bond_style bpm/rotational`.
        LammpsBpmRotational(LammpsBpmRotational),
    }
}

impl BondModel {
    /// Whether the law acts on its broken bond in place of a contact law
    /// ([`BondLaw::ACTS_WHEN_BROKEN`]).
    pub fn acts_when_broken(&self) -> bool {
        struct Q;
        impl BondVisitor for Q {
            type Output = bool;
            fn visit<B: BondLaw>(self, _: &B) -> bool {
                B::ACTS_WHEN_BROKEN
            }
        }
        self.visit(Q)
    }
}
