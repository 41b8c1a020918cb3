#define TSIM_GIT "0c5b32a"
