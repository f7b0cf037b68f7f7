//! Plain occupancy images (PNG, PGM): to be written.
