#define TSIM_GIT "df4e04a"
