//! `mindartc experiment`: the paper's grid of conditions, seeded runs in parallel, Tables 1 and 2 with Welch t-tests.
