//! PNG plots of a test (placeholder until the plots land).
