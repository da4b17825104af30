#version 450
// Surface shadow map, fragment stage: depth only (surface_shadow.vert).
void main() {
}
