// Module simulation.
