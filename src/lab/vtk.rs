//! VTK output (placeholder until it lands).
