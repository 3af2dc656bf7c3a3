"""The physics: configurations as energies and virtual work, Hamilton's principle in code, every method's model structure."""
