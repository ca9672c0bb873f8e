"""The horse's skinned body mesh (implicit surface, marching cubes, skin weights)."""
