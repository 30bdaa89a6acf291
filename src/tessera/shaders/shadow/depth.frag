#version 430 core
// Depth only: the rasteriser writes depth; there is no colour attachment.
void main() {
}
