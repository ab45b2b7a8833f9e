// Module features.
