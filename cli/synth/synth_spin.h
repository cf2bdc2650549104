/*
 * arrest-synth --spin: synthetic calibration spins (docs/pattern.md, "Synthetic spins"): a
 * TrackBot turning its antenna in place next to a Leader at a known bearing, revolutions
 * alternating counter-clockwise and clockwise over less than 360 degrees, sparse beacons at
 * orientations off the sweep grid, multipath, shadowing, loss and duplicated rows.
 */
#ifndef SYNTH_SPIN_H
#define SYNTH_SPIN_H

/**
 * @brief The --spin mode's own command line (argv[0] is "--spin").
 * @return the exit status: 0, 1 (runtime error), 2 (usage error)
 */
int synth_spin_main(int argc, char **argv);

#endif /* SYNTH_SPIN_H */
