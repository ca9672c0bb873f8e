"""Exports: the JSON gait library for the game and OpenUSD (UsdSkel) for DCC tools."""
