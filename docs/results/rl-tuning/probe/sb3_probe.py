"""Quick plain-SB3 probe on m2r state envs. Prints eval returns + score over training."""
import argparse, json, time, sys
import numpy as np, torch, gymnasium as gym
import m2r.envs
from stable_baselines3 import SAC, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize, DummyVecEnv, VecMonitor
from stable_baselines3.common.callbacks import BaseCallback
torch.set_num_threads(1)
p = argparse.ArgumentParser()
p.add_argument("--env", default="m2r/EdgeFollow-v0"); p.add_argument("--algo", default="sac")
p.add_argument("--steps", type=int, default=30000); p.add_argument("--gamma", type=float, default=0.95)
p.add_argument("--rs", type=float, default=1.0); p.add_argument("--norm-obs", type=int, default=0)
p.add_argument("--norm-rew", type=int, default=0); p.add_argument("--n-envs", type=int, default=1)
p.add_argument("--n-steps", type=int, default=2048); p.add_argument("--batch", type=int, default=64)
p.add_argument("--gs", type=int, default=1); p.add_argument("--ls", type=int, default=10000)
p.add_argument("--ent", default="auto"); p.add_argument("--lr", type=float, default=3e-4)
p.add_argument("--eval-every", type=int, default=10000); p.add_argument("--seed", type=int, default=0)
p.add_argument("--epochs", type=int, default=10); p.add_argument("--gae", type=float, default=0.95)
p.add_argument("--log-std", type=float, default=0.0); p.add_argument("--tag", default="")
p.add_argument("--net", default="256,256"); p.add_argument("--shape", type=int, default=0)
a = p.parse_args()
REF = {"m2r/EdgeFollow-v0": (-36.0, -15.4), "m2r/ObjectPush-v0": (-212, -47), "m2r/SurfaceFollowVert-v0": (-40, -0.3)}
class Scale(gym.Wrapper):
    """rs scale; with --shape, potential-based: r' = r_t - r_{t-1}/(1-g) ... (r_t - r_{t-1})/(1-g)"""
    def reset(self, **kw):
        self.prev = None
        return self.env.reset(**kw)
    def step(self, act):
        o, r, te, tr, i = self.env.step(act)
        if a.shape:
            prev = r if self.prev is None else self.prev
            g = a.gamma
            rr = (r - prev / (1 - g)) if te else (r - prev) / (1 - g)
            self.prev = r
            r = rr
        return o, r * a.rs, te, tr, i
venv = make_vec_env(a.env, n_envs=a.n_envs, seed=a.seed, env_kwargs={"obs_mode": "state"}, wrapper_class=Scale)
if a.norm_obs or a.norm_rew:
    venv = VecNormalize(venv, norm_obs=bool(a.norm_obs), norm_reward=bool(a.norm_rew), gamma=a.gamma)
evenv = gym.make(a.env, obs_mode="state")
net = [int(x) for x in a.net.split(",")]
def evaluate(model, n=10):
    rets = []
    for ep in range(n):
        o, _ = evenv.reset(seed=10_000 + ep); done = False; R = 0
        while not done:
            if isinstance(venv, VecNormalize): oo = venv.normalize_obs({k: v[None] for k, v in o.items()})
            else: oo = {k: v[None] for k, v in o.items()}
            act, _ = model.predict(oo, deterministic=True)
            o, r, te, tr, _ = evenv.step(act[0]); R += r; done = te or tr
        rets.append(R)
    return float(np.mean(rets))
t0 = time.time(); hist = []
class CB(BaseCallback):
    def _on_step(self):
        if self.num_timesteps % a.eval_every < a.n_envs:
            R = evaluate(self.model); z, e = REF[a.env]; s = (R - z) / (e - z)
            hist.append((self.num_timesteps, round(R, 2), round(s, 3), round(time.time() - t0)))
            print(a.tag, hist[-1], flush=True)
        return True
pk = dict(net_arch=net)
if a.algo == "sac":
    model = SAC("MultiInputPolicy", venv, gamma=a.gamma, learning_starts=a.ls, gradient_steps=a.gs, batch_size=a.batch if a.batch!=64 else 256,
                ent_coef=a.ent, learning_rate=a.lr, seed=a.seed, policy_kwargs=pk, train_freq=1)
else:
    pk["log_std_init"] = a.log_std
    model = PPO("MultiInputPolicy", venv, gamma=a.gamma, n_steps=a.n_steps, batch_size=a.batch, n_epochs=a.epochs,
                gae_lambda=a.gae, learning_rate=a.lr, seed=a.seed, policy_kwargs=pk, ent_coef=float(a.ent) if a.ent!="auto" else 0.0)
model.learn(a.steps, callback=CB())
print("FINAL", a.tag, json.dumps(vars(a)), hist[-1], flush=True)
