// Module matching.
