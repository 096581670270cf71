"""Controllers: receding-horizon ergodic control by Sequential Action Control (SAC)."""
