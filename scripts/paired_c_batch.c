/* The program of scripts/paired_c_batch: old (o*) and new (n*) emitted headers, alternated. */
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <time.h>
#include <math.h>
/* The headers o<order>.h, n<order>.h and RUN_ORDERS (a run per order), written by
   scripts/paired_c_batch for its ORDERS. */
#include "orders.h"
#ifdef RUNTIME_AXES
/* examples/paper_arm.toml's lines, [direction, moment] base to tip. */
static const double axes[18] = {1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
  0.707106781186548, 0.0, 0.707106781186548, 0.353553390593274, 0.0, -0.353553390593274,
  -0.707106781186548, -0.707106781186548, 0.0, 1.0, -1.0, 0.0};
#define AXT const double *,
#define AX axes,
#else
#define AXT
#define AX
#endif
static double now(void){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+t.tv_nsec*1e-9;}
typedef void (*many_t)(size_t, AXT const double*, double*, uint32_t*);
typedef void (*one_t)(AXT const double*, double*, uint32_t*);
typedef void (*fk_t)(AXT const double*, double*);
static int cmp(const void*a,const void*b){double x=*(double*)a,y=*(double*)b;return x<y?-1:x>y;}
#define N 1024
#define R 301
static void run(const char*name,int tl,int jl,int fjl,int sl,fk_t fk,many_t om,many_t nm,one_t o1,one_t n1){
  double *t=malloc(sizeof(double)*tl*N),*j=malloc(sizeof(double)*jl*N),*fj=malloc(sizeof(double)*fjl);
  uint32_t *s=malloc(4*sl*N), *s2=malloc(4*sl*N); double *j2=malloc(sizeof(double)*jl*N);
  srand(7);
  for(int i=0;i<N;i++){for(int k=0;k<fjl;k++) fj[k]=(rand()/(double)RAND_MAX-0.5)*(k%4==0?4.0:1.0); fk(AX fj,t+(size_t)i*tl);}
  double tm[4][R];
  for(int r=0;r<R;r++){
    /* Old first in even rounds, new first in odd ones: neither gets the other's cache. */
    int old_first=r%2==0;
    for(int k=0;k<2;k++){ int old=(k==0)==old_first; double a=now();
      if(old) om(N,AX t,j,s); else nm(N,AX t,j2,s2);
      tm[old?0:1][r]=(now()-a)/N*1e9; }
    if(r%10==0) for(int k=0;k<2;k++){ int old=(k==0)==(r%20==0); double a=now();
      for(int i=0;i<N;i++){ if(old) o1(AX t+(size_t)i*tl,j+(size_t)i*jl,s+(size_t)i*sl); else n1(AX t+(size_t)i*tl,j2+(size_t)i*jl,s2+(size_t)i*sl); }
      tm[old?2:3][r/10]=(now()-a)/N*1e9; }
  }
  int same=0, valid=0; for(int i=0;i<N*sl;i++){ same+= s[i]==s2[i]; valid += s2[i]==15; }
  double maxd=0; for(int i=0;i<N;i++) for(int b=0;b<sl;b++) if(s2[i*sl+b]==15) for(int k=0;k<jl/sl;k++){ double x=j[i*jl+b*(jl/sl)+k], y=j2[i*jl+b*(jl/sl)+k]; double d=fabs(x-y)/fmax(1,fabs(x)); if(d>maxd) maxd=d; }
  qsort(tm[0],R,sizeof(double),cmp); qsort(tm[1],R,sizeof(double),cmp);
  int RS=R/10+1; qsort(tm[2],RS,sizeof(double),cmp); qsort(tm[3],RS,sizeof(double),cmp);
  /* With SWAPPED the old build's kernels are in the n slot and the new build's in the o slot. */
#ifdef SWAPPED
  enum { OB = 1, NB = 0, OS = 3, NS = 2 };
#else
  enum { OB = 0, NB = 1, OS = 2, NS = 3 };
#endif
  printf("%s batch ns/target: old min %.1f med %.1f | new min %.1f med %.1f | new/old med %.3f || single old med %.1f new med %.1f (%.3f) | status same %d/%d valid %d maxreldiff %.2e\n",
    name, tm[OB][0], tm[OB][R/2], tm[NB][0], tm[NB][R/2], tm[NB][R/2]/tm[OB][R/2], tm[OS][RS/2], tm[NS][RS/2], tm[NS][RS/2]/tm[OS][RS/2], same, N*sl, valid, maxd);
}
int main(void){
  for(int rep=0;rep<2;rep++){
  RUN_ORDERS
  }
  return 0;
}
