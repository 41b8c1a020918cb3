#define TSIM_GIT "5daaeef"
