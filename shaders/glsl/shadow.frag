// Twin of shaders::ShadowFS: depth only.
#version 450
void main() {}
