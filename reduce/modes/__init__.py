"""Component-mode families: constraint (V), warping (W_d) and normal (W_f) modes."""
