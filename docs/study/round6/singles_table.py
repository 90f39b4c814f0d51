import sys; sys.path.insert(0,'/tmp/study')
exec(open('split_variants.py').read().split("D={}")[0])
import collections
data=pickle.load(open('/tmp/study/cache2.pkl','rb'))
def cost(R,a,b):
    v=np.sort(R[np.ix_(a,b)].ravel())[:3]; return v.mean()
for t in data:
    if t['group']=='synth': continue
    R,_=ranges(dist_series(t['P']))
    lab,k=spectral(range_affinity(R)); lab=gap_split2(lab,R,c=3)
    cnt=collections.Counter(lab)
    for g,c in cnt.items():
        if c!=1: continue
        i=np.where(lab==g)[0][0]
        segs=[(np.min(R[i,np.where(lab==h)[0]]),h) for h in cnt if h!=g]; segs.sort()
        (d1,h1),(d2,h2)=segs[0],segs[1]
        j1=np.where(lab==h1)[0]; j2=np.where(lab==h2)[0]
        # h1's own nearest other segment cost
        others=[(cost(R,j1,np.where(lab==h)[0]),h) for h in cnt if h not in (g,h1)]; others.sort()
        tr=t['truth'].get(t['labels'][i],'-'); maj=collections.Counter(t['truth'].get(t['labels'][j],'-') for j in j1).most_common(1)[0][0]
        inner=np.median(np.sort(R[np.ix_(j1,j1)]+np.diag(np.full(len(j1),np.inf)),axis=1)[:,0]) if len(j1)>1 else np.nan
        print('%-22s %-12s truth %-10s near %-10s d1 %6.1f d2 %6.1f  h1-next cost %6.1f inner %5.1f  -> %s'%(t['name'][:22],t['labels'][i].split(':')[-1][:12],tr,maj,d1,d2,others[0][0],inner,'RIGHT' if tr==maj else 'wrong'))
