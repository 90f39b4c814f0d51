from lib import *
from sym import *
def meet(lab,pi):
    key=[(lab[i],lab[pi[i]]) for i in range(len(lab))]
    u={k:n for n,k in enumerate(sorted(set(key)))}; return np.array([u[k] for k in key])
def join(lab,pi):
    M=len(lab); par=list(range(M))
    def f(a):
        while par[a]!=a: par[a]=par[par[a]]; a=par[a]
        return a
    for i in range(M):
        for j in range(M):
            if lab[i]==lab[j]: par[f(i)]=f(j); par[f(pi[i])]=f(pi[j])
    r=[f(i) for i in range(M)]; u={k:n for n,k in enumerate(sorted(set(r)))}; return np.array([u[k] for k in r])

def meet_partial(lab, pi, R):
    """split each cluster by the cluster of its members' mirror images; only paired markers vote;
    unpaired members join the group with the smallest mean range to them."""
    M=len(lab); out=-np.ones(M,int); nxt=0; idx=np.arange(M)
    for g in np.unique(lab):
        mem=np.where(lab==g)[0]; pm=[i for i in mem if pi[i]!=i]
        keys=sorted(set(lab[pi[i]] for i in pm))
        if len(keys)<=1:
            out[mem]=nxt; nxt+=1; continue
        grp={k:[i for i in pm if lab[pi[i]]==k] for k in keys}
        base=nxt
        for a,k in enumerate(keys): out[grp[k]]=base+a
        for i in mem:
            if pi[i]==i:
                a=int(np.argmin([R[i,grp[k]].mean() for k in keys])); out[i]=base+a
        nxt+=len(keys)
    return out
