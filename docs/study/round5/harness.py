from lib import *
import copy
def variants(trials, halves=True):
    out=[]
    for t in trials:
        out.append(t)
        if halves and not t['synth']:
            T=len(t['P'])
            for h,sl in (('h1',slice(0,T//2)),('h2',slice(T//2,T))):
                u=dict(t); u['P']=t['P'][sl]; u['name']=t['name']+':'+h; out.append(u)
    return out
def summarize(rows, keys):
    groups={'dev':lambda n:':' not in n and not n.startswith(('arm_','human','quad','walk')),
            'halves':lambda n:':' in n,'syn':lambda n:n.startswith(('arm_','human','quad','walk'))}
    base=keys[0]
    for k in keys:
        s=[]
        for g,f in groups.items():
            v=[r[k] for n,r in rows if f(n)]; b=[r[base] for n,r in rows if f(n)]
            if not v: continue
            wins=sum(1 for a,c in zip(v,b) if a>c+1e-9); loss=sum(1 for a,c in zip(v,b) if a<c-1e-9)
            s.append('%s %.3f/%.3f (+%d-%d)'%(g,np.mean(v),np.min(v),wins,loss))
        print('%-12s'%k,' | '.join(s))
