/* cmu_sample: the vendored CMU AMC files (data/cmu/subjects/), each with its
 * skeleton and frame count, for the tests and benchmarks that walk all of
 * them. Paths are relative to data/cmu/subjects/. Header-only: one static
 * table per including file. */
#ifndef MR_TESTS_CMU_SAMPLE_H
#define MR_TESTS_CMU_SAMPLE_H

static const struct cmu_sample_file {
    const char *asf, *amc;
    int frames; /* frames in the file (120 fps) */
} cmu_sample[] = {
    {"07/07.asf", "07/07_01.amc", 316},      {"07/07.asf", "07/07_02.amc", 329},
    {"07/07.asf", "07/07_03.amc", 415},      {"07/07.asf", "07/07_04.amc", 449},
    {"07/07.asf", "07/07_05.amc", 517},      {"07/07.asf", "07/07_06.amc", 417},
    {"07/07.asf", "07/07_07.amc", 379},      {"07/07.asf", "07/07_08.amc", 362},
    {"07/07.asf", "07/07_09.amc", 306},      {"07/07.asf", "07/07_10.amc", 301},
    {"07/07.asf", "07/07_11.amc", 315},      {"09/09.asf", "09/09_06.amc", 141},
    {"131/131.asf", "131/131_04.amc", 1086}, {"135/135.asf", "135/135_06.amc", 3261},
    {"02/02.asf", "02/02_01.amc", 343},      {"02/02.asf", "02/02_02.amc", 298},
};
#define CMU_SAMPLE_N ((int)(sizeof cmu_sample / sizeof cmu_sample[0]))

#endif
