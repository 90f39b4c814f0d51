import numpy as np
from scipy.optimize import linear_sum_assignment

def fib_sphere(n=300):
    i=np.arange(n)+0.5; phi=np.arccos(1-2*i/n); th=np.pi*(1+5**0.5)*i
    v=np.stack([np.cos(th)*np.sin(phi),np.sin(th)*np.sin(phi),np.cos(phi)],1)
    return v[v[:,2]>=0] if False else v[:n//2]  # hemisphere suffices (n and -n same plane)

def reflect(X,n,c):
    return X-2*((X-c)@n)[:,None]*n[None,:]

def match_plane(X,n,c):
    Y=reflect(X,n,c)
    C=np.sqrt(((Y[:,None,:]-X[None,:,:])**2).sum(-1))
    r,p=linear_sum_assignment(C)
    return p, C[r,p]

def fit_mirror_frame(X, iters=10, ndir=300):
    """X: m x 3 positions (all present). returns permutation p (p[i]=mirror of i), per-marker cost"""
    c=X.mean(0); best=None
    for n in fib_sphere(ndir):
        p,cost=match_plane(X,n,c); s=np.median(cost)
        if best is None or s<best[0]: best=(s,n,c)
    s,n,c=best
    for _ in range(iters):
        p,cost=match_plane(X,n,c)
        V=X-X[p]; keep=(p!=np.arange(len(X)))&(cost<=np.median(cost)*3+1e-9)
        if keep.sum()<2: break
        S=V[keep].T@V[keep]; w,E=np.linalg.eigh(S); n=E[:,-1]
        mid=(X+X[p])/2; c=mid[keep].mean(0)
        c=c  # plane through mean of midpoints
    p,cost=match_plane(X,n,c)
    return p,cost,n,c

def mirror_pairing(P, nframes=30, seed=0):
    """P: T x M x 3 with NaN. Label-free left/right pairing by per-frame mirror-plane fits and voting.
    returns pi (involution; pi[i]=i for unpaired/midline)"""
    T,M,_=P.shape
    vis=~np.isnan(P).any(2)
    cnt=vis.sum(1)
    # frames spread over time among those with the most markers visible
    order=np.argsort(-cnt,kind='stable'); good=order[:max(nframes*4,1)]
    good=np.sort(good); sel=good[np.linspace(0,len(good)-1,min(nframes,len(good))).astype(int)]
    votes=np.zeros((M,M)); seen=np.zeros(M)
    for f in sel:
        idx=np.where(vis[f])[0]
        p,cost,n,c=fit_mirror_frame(P[f,idx])
        for a,b in enumerate(p): votes[idx[a],idx[b]]+=1
        seen[idx]+=1
    V=votes+votes.T
    # symmetric assignment maximizing votes
    r,p=linear_sum_assignment(-V)
    pi=np.arange(M)
    for i in range(M):
        j=p[i]
        if p[j]==i and V[i,j]>=seen[i]*0.5*2*0.5: pi[i]=j   # consistent and in >=half the frames
    return pi, V

def name_pairing(labels):
    import re
    M=len(labels); pi=np.arange(M)
    def swap(l):
        pre=''
        if ':' in l: pre,l=l.split(':',1); pre+=':'
        cands=[]
        for a,b in [('L','R'),('R','L'),('l','r'),('r','l')]:
            if l.startswith(a): cands.append(pre+b+l[1:])
            if l.endswith(a): cands.append(pre+l[:-1]+b)
            for sep in ['.','_']:
                if sep+a+sep in l: cands.append(pre+l.replace(sep+a+sep,sep+b+sep))
                if l.startswith(a+sep): cands.append(pre+b+l[1:])
        cands+= [pre+l.replace('G','D')] if l.endswith('G') else []
        return cands
    idx={l:i for i,l in enumerate(labels)}
    for i,l in enumerate(labels):
        for c in swap(l):
            if c in idx and c!=l: pi[i]=idx[c]; break
    return pi

def cmds(Dm, dim=3):
    M=len(Dm); J=np.eye(M)-1/M; B=-0.5*J@(Dm**2)@J
    w,V=np.linalg.eigh(B); w=w[::-1][:dim]; V=V[:,::-1][:,:dim]
    return V*np.sqrt(np.maximum(w,0))

def median_dist(D):
    import warnings; warnings.simplefilter('ignore')
    Dm=np.nanmedian(D,axis=0); big=np.nanmax(Dm); Dm=np.where(np.isnan(Dm),big,Dm); np.fill_diagonal(Dm,0); return Dm

def mirror_pairing_mds(D, R=None):
    Dm=median_dist(D); X=cmds(Dm)
    p,cost,n,c=fit_mirror_frame(X)
    M=len(p); pi=np.arange(M)
    for i in range(M):
        if p[p[i]]==i: pi[i]=p[i]
    return pi, cost, Dm

def refine_pairing(pi0, A, Dm, R, iters=10, wall=0.0):
    M=len(pi0); pi=pi0.copy()
    W=A.copy()
    for _ in range(iters):
        # C[i,a] = sum_j W_ij |Dm_ij - Dm_{a,pi(j)}|
        Dp=Dm[:,pi]          # Dp[a,j]=Dm[a,pi(j)]
        C=np.zeros((M,M))
        for i in range(M):
            C[i]=(W[i][None,:]*np.abs(Dm[i][None,:]-Dp)).sum(1)
        C=C+C.T
        r,p=linear_sum_assignment(C)
        new=np.arange(M)
        for i in range(M):
            if p[p[i]]==i: new[i]=p[i]
        if np.all(new==pi): break
        pi=new
    return pi

def verify_pairing(pi, A, Dm, R):
    M=len(pi); Dp=Dm[np.ix_(pi,pi)]
    w=A/np.maximum(A.sum(1,keepdims=True),1e-300)
    e=(w*np.abs(Dm-Dp)).sum(1); s=(w*R).sum(1)
    return e, s

def pairing_full(P, D, R, A, verify_c=1.0):
    pv,V=mirror_pairing(P)
    Dm=median_dist(D)
    pi=refine_pairing(pv,A,Dm,R)
    e,s=verify_pairing(pi,A,Dm,R)
    ok=np.array([ (pi[i]!=i) and e[i]<=verify_c*s[i] and e[pi[i]]<=verify_c*s[pi[i]] for i in range(len(pi))])
    out=np.where(ok,pi,np.arange(len(pi)))
    return out, pi, e, s

def verify2(pi, A, Dm, R, c=1.0, iters=10):
    """drop pairs whose rigid neighbourhood (affinity-weighted, over paired neighbours only)
    is distorted by more than c x its own range scale. Iterate until stable."""
    M=len(pi); pi=pi.copy(); idx=np.arange(M)
    for _ in range(iters):
        paired=pi!=idx
        Dp=Dm[np.ix_(pi,pi)]
        W=A*paired[None,:]
        W[idx,pi]=0; np.fill_diagonal(W,0)
        den=np.maximum(W.sum(1),1e-300)
        e=(W*np.abs(Dm-Dp)).sum(1)/den; s=(W*R).sum(1)/den
        r=np.where(W.sum(1)>0,e/np.maximum(s,1e-9),np.inf)
        bad=paired & ((r>c)|(r[pi]>c))
        if not bad.any(): break
        # drop worst pair only (greedy), recompute
        worst=np.argmax(np.where(paired,np.maximum(r,r[pi]),-1))
        j=pi[worst]; pi[worst]=worst; pi[j]=j
    return pi
