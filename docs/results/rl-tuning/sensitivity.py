"""EdgeFollow: returns of hand-written state policies (10 episodes, seeds 777000+): how precise a policy must be."""
import numpy as np, gymnasium as gym, m2r.envs, math
env = gym.make("m2r/EdgeFollow-v0", obs_mode="state")
def run(pol, n=10):
    R=[]
    for s in range(n):
        o,_ = env.reset(seed=777000+s); done=False; tot=0
        while not done:
            o,r,te,tr,_ = env.step(pol(o["state"])); tot+=r; done = te or tr
        R.append(tot)
    return np.mean(R)
def scaled(v):
    m = np.max(np.abs(v)); return (v/m if m>1 else v).astype(np.float32)
for err in [0, 2, 5, 10]:
    e = math.radians(err)
    print("heading err", err, run(lambda s: scaled(np.array([math.cos(s[9]+e), math.sin(s[9]+e)]))))
print("clip of 2x dir", run(lambda s: np.clip(2*np.array([math.cos(s[9]), math.sin(s[9])]),-1,1).astype(np.float32)))
print("half speed", run(lambda s: 0.5*np.array([math.cos(s[9]), math.sin(s[9])],np.float32)))
print("toward goal", run(lambda s: scaled(np.array([s[6]-s[0], s[7]-s[1]])*100)))
