// Module servoing.
