//! Hair geometry for nalu-rs: the head and skull-cap meshes, guide-hair growth, Bezier
//! tessellation of guides and the seed's 3-guide interpolation into render hairs.
