//! Hair rendering for nalu-rs: Marschner et al. 2003 shading through factored lookup tables and
//! Kim & Neumann opacity shadow maps.
