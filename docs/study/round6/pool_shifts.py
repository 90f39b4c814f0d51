import sys, numpy as np, fbm
sys.path.insert(0,'/tmp/study')
from lib import dist_series
D='/work/shared/data/'
groups={
 'walks 1-5': [D+'c3d.org-samples/sample_26/Walking_Hybrid_1_%d.c3d'%i for i in range(1,6)],
 'walk1+standing(2006)': [D+'c3d.org-samples/sample_26/Walking_Hybrid_1_1.c3d', D+'c3d.org-samples/sample_26/Standing_Hybrid_1.c3d'],
 'walk1+standing2(2004)': [D+'c3d.org-samples/sample_26/Walking_Hybrid_1_1.c3d', D+'c3d.org-samples/sample_26/Standing_Hybrid_2.c3d'],
 's25': [D+'c3d.org-samples/sample_25/analogfpscale03.c3d', D+'c3d.org-samples/sample_25/analogfpscale04.c3d'],
 'cadop': [D+'cadop-pyCGM/Movement_trial.c3d', D+'cadop-pyCGM/Static_trial.c3d'],
 'MAC walk+jump': [D+'c3d.org-samples/sample_00/Motion_Analysis_Corporation/Walk1.c3d', D+'c3d.org-samples/sample_00/Motion_Analysis_Corporation/Sample_Jump2.c3d'],
 'synth walk+rom': ['/tmp/study/synth/walk_pool.trc','/tmp/study/synth/rom_pool.trc'],
}
for name,files in groups.items():
    recs=[fbm.read(f) for f in files]
    common=[l for l in recs[0].labels if all(l in r.labels for r in recs[1:])]
    stats=[]
    for r in recs:
        idx=[r.labels.index(l) for l in common]
        P=np.asarray(r.points)[:,idx,:].astype(np.float64)
        Dd=dist_series(P)
        with np.errstate(all='ignore'):
            import warnings; warnings.simplefilter('ignore')
            q=np.nanpercentile(Dd,[0.5,50,99.5],axis=0)
        stats.append(q)
    med=np.stack([s[1] for s in stats]); rng=np.stack([s[2]-s[0] for s in stats])
    shift=np.nanmax(med,0)-np.nanmin(med,0); spread=np.nanmax(rng,0)
    M=len(common); pooledR=np.nanmax(rng,0)
    rows=[]
    for i in range(M):
        nb=[j for j in np.argsort(np.where(np.arange(M)==i,np.inf,np.nan_to_num(pooledR[i],nan=np.inf))) if j!=i][:2]
        for j in nb:
            rows.append((shift[i,j]/max(spread[i,j],0.5), common[i].split(':')[-1], common[j].split(':')[-1], shift[i,j], spread[i,j]))
    rows.sort(reverse=True)
    nbig=sum(r[0]>2 for r in rows)
    print('== %-24s markers %d  nearest pairs with shift > 2x spread: %d of %d; top:'%(name,M,nbig,len(rows)), ' '.join('%s-%s %.1f/%.1f'%(a,b,s,p) for _,a,b,s,p in rows[:4]))
