//! Specimen genesis (placeholder until the genesis lands).
