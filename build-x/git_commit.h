#define TSIM_GIT "389d1d7"
