"""Robust comparison: each dev trial -> full + 10 contiguous sub-windows of 60% of frames (evenly spaced
starts). Reports mean ARI per trial over the 11 versions, and win/loss counts vs baseline."""
from lib import *
from corr import series
from coh_pipe import coh_matrix
from sym import *
from symops import *
from win_pipe import win_range, R_from, edges_s
import warnings, sys, pickle; warnings.simplefilter('ignore')
def subwindows(t, n=10, frac=0.6):
    T=len(t['P']); L=int(frac*T); out=[('full',t)]
    for s in np.linspace(0,T-L,n).astype(int):
        u=dict(t); u['P']=t['P'][s:s+L]; out.append((f'w{s}',u))
    return out
def methods(t):
    D=dist_series(t['P']); R,n=ranges(D)
    lab0=baseline(R); res={'base':score(t,lab0)}; ks={'base':len(set(lab0))}
    C=coh_matrix(series(D,t['rate'],'level'),R,2); lab=baseline(R*(1+C)); res['coh_l2']=score(t,lab); ks['coh_l2']=len(set(lab))
    Cd=coh_matrix(series(D,t['rate'],'diff'),R,2); lab=baseline(R*(1+Cd)); res['coh_d2']=score(t,lab); ks['coh_d2']=len(set(lab))
    A=range_affinity(R); pv,V=mirror_pairing(t['P']); Dm=median_dist(D); pr=refine_pairing(pv,A,Dm,R); pf=verify2(pr,A,Dm,R,1.0)
    lab=meet_partial(lab0,pf,R); res['sym_meet']=score(t,lab); ks['sym_meet']=len(set(lab))
    lab=meet_partial(lab0,name_pairing(t['labels']),R); res['sym_meet_ORACLEpair']=score(t,lab); ks['sym_meet_ORACLEpair']=len(set(lab))
    Rw,cnt=win_range(D,edges_s(len(D),t['rate'],1.0)); Rw=R_from(Rw,cnt,R); lab=baseline(Rw); res['win1s']=score(t,lab); ks['win1s']=len(set(lab))
    return res,ks
if __name__=='__main__':
    which=sys.argv[1] if len(sys.argv)>1 else 'dev'
    trials=load(False) if which=='dev' else load(True)
    allrows=[]
    for t in trials:
        per=[]
        for nm,u in (subwindows(t) if which=='dev' else [('full',t)]):
            res,ks=methods(u); per.append(res); allrows.append((t['name'],nm,res,ks))
        keys=list(per[0])
        print('%-22s'%t['name'][:22],' '.join('%s %.3f'%(k,np.mean([r[k] for r in per])) for k in keys),flush=True)
    pickle.dump(allrows,open(f'/tmp/study/robust_{which}.pkl','wb'))
    keys=list(allrows[0][2])
    for k in keys:
        d=[r[k]-r['base'] for _,_,r,_ in allrows]
        full=[r[k] for _,nm,r,_ in allrows if nm=='full']
        print('%-20s full-mean %.3f  all-versions mean %.3f  mean diff %+.3f  wins %d losses %d (of %d)'%(k,np.mean(full),np.mean([r[k] for _,_,r,_ in allrows]),np.mean(d),sum(x>1e-9 for x in d),sum(x<-1e-9 for x in d),len(d)))
