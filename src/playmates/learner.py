"""The learner: a classifier of "does this action on this object make a sound" (Sect. 3.4, 7.2).

The paper trains a 2-class SVM with a linear kernel (LibSVM in WEKA), in batch after N
interactions. Here:

- ``svm``: scikit-learn's ``SVC(kernel="linear", C=1)``, i.e. LibSVM. The experiment runner
  fits tens of thousands of 28-sample sets, where SVC's input validation costs ~10x the solver,
  so :func:`fit_model` calls the same LibSVM entry point SVC calls (``sklearn.svm._libsvm.fit``)
  with SVC's own arguments. ``engine="sklearn"`` goes through ``SVC`` instead; the tests and the
  benchmark check that both give bit-identical coefficients and predictions. ``_libsvm`` is
  private: where it is missing or its call no longer fits (another scikit-learn), the fit falls
  back to ``SVC`` with one :class:`LibsvmFallbackWarning` per process, and stays there.
- ``naive-bayes``: Bernoulli naive Bayes with Laplace smoothing (scikit-learn's
  ``BernoulliNB(alpha=1)``) on the same one-hot input: class-conditional probabilities of every
  input variable, as WEKA's NaiveBayes estimates them for nominal attributes. It is a linear
  function in log-odds, so its confidence of sound is the log-odds (threshold 0; use
  ``Model.probability`` for P(sound)).
- ``tree``: ``DecisionTreeClassifier(criterion="entropy", min_samples_leaf=2)``, the nearest
  scikit-learn tree to WEKA's C4.5 (J48) defaults (information gain, at least 2 per leaf).

A training set with a single class predicts that class everywhere (what LibSVM does), for
every classifier. The "confidence of sound" is the SVM's decision value ``w.x + b``, naive
Bayes' log-odds or the tree's probability of sound; a pair is predicted to sound when its
confidence is above ``Model.threshold`` (0, 0 and 0.5). ``class_weight="balanced"`` reweights
the classes (optional; the paper does not weight).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from playmates.domain import ActionSpec, Domain, DomainError, Interaction, ObjectSpec

__all__ = ["CLASSIFIERS", "LibsvmFallbackWarning", "Model", "Learner", "fit_model", "class_weights"]

CLASSIFIERS: tuple[str, ...] = ("svm", "naive-bayes", "tree")
LABELS = {"svm": "SVM", "naive-bayes": "Naive Bayes", "tree": "Decision tree"}


@dataclass(frozen=True)
class Model:
    """A fitted classifier reduced to what prediction needs.

    ``kind`` is ``constant`` (single-class training set), ``linear`` (SVM: ``w``, ``b``) or
    ``proba`` (an estimator with predict_proba).
    """

    kind: str
    threshold: float
    constant: bool = False
    w: np.ndarray | None = None
    b: float = 0.0
    estimator: object | None = field(default=None, compare=False)
    examples: int = 0
    positives: int = 0
    classifier: str = "svm"
    log_odds: bool = False  # naive Bayes: scores are log P(sound|x) - log P(silence|x)

    def probability(self, x: np.ndarray) -> np.ndarray:
        """P(sound | x) where the classifier has one (naive Bayes, tree, single class)."""
        if self.kind == "linear" and not self.log_odds:
            raise DomainError("an SVM has no probability of sound; use scores()")
        s = self.scores(x)
        if self.log_odds:
            return 1.0 / (1.0 + np.exp(-s))
        return np.clip(s, 0.0, 1.0)

    def scores(self, x: np.ndarray) -> np.ndarray:
        """Confidence of sound for each row of ``x``."""
        if self.kind == "constant":
            lo = -1.0 if self.threshold == 0.0 else 0.0
            return np.full(x.shape[0], 1.0 if self.constant else lo)
        if self.kind == "linear":
            return x @ self.w + self.b
        proba = self.estimator.predict_proba(x)
        classes = list(self.estimator.classes_)
        return proba[:, classes.index(1.0)]

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted outcome (sound = True) for each row of ``x``."""
        return self.scores(x) > self.threshold


def class_weights(y: np.ndarray, class_weight: str | None) -> np.ndarray:
    """Per-class weights (no-sound, sound) as SVC computes them."""
    if class_weight is None:
        return np.ones(2)
    if class_weight != "balanced":
        raise DomainError(f"class_weight is None or 'balanced', not {class_weight!r}")
    counts = np.bincount(y.astype(np.intp), minlength=2).astype(float)
    return len(y) / (2.0 * counts)


def _fit_svm_libsvm(x: np.ndarray, y: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, float]:
    from sklearn.svm import _libsvm  # the entry point SVC.fit calls

    _libsvm.set_verbosity_wrap(0)  # as SVC(verbose=False) does before every fit
    out = _libsvm.fit(
        np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64),
        svm_type=0, kernel="linear", C=1.0, nu=0.5, probability=0, degree=3, shrinking=1,
        tol=1e-3, cache_size=200.0, coef0=0.0, gamma=1.0 / x.shape[1] if x.shape[1] else 1.0,
        epsilon=0.0, max_iter=-1, random_seed=0, class_weight=weights,
        sample_weight=np.empty(0),
    )
    sv, dual, intercept = out[1], out[3], out[4]
    # SVC flips the sign of the binary solution so that positive means classes_[1] (sound).
    return (-dual) @ sv, float(-intercept[0])


class LibsvmFallbackWarning(RuntimeWarning):
    """scikit-learn's private LibSVM entry point is missing or changed; SVC is used instead."""


#: Set when the private entry point failed once: every later fit goes through SVC directly.
_LIBSVM_BROKEN: str | None = None


def _fit_svm_fast(x: np.ndarray, y: np.ndarray, class_weight: str | None) -> tuple[np.ndarray, float]:
    """The private LibSVM call, or SVC when it is missing or no longer fits (one warning)."""
    global _LIBSVM_BROKEN
    if _LIBSVM_BROKEN is None:
        try:
            w, b = _fit_svm_libsvm(x, y, class_weights(y, class_weight))
            if np.shape(w) != (1, x.shape[1]) or not np.all(np.isfinite(w)) or not np.isfinite(b):
                raise ValueError(f"it returned coefficients of shape {np.shape(w)}, not (1, {x.shape[1]})")
            return w, b
        except (ImportError, AttributeError, TypeError, ValueError, IndexError) as exc:
            import sklearn

            _LIBSVM_BROKEN = f"{type(exc).__name__}: {exc}"
            warnings.warn(
                f"scikit-learn {sklearn.__version__}'s private sklearn.svm._libsvm.fit is missing or changed "
                f"({_LIBSVM_BROKEN}); fitting with sklearn.svm.SVC instead (same model, ~20x slower per fit)",
                LibsvmFallbackWarning, stacklevel=3)
    return _fit_svm_sklearn(x, y, class_weight)


def _fit_svm_sklearn(x: np.ndarray, y: np.ndarray, class_weight: str | None
                     ) -> tuple[np.ndarray, float]:
    from sklearn.svm import SVC

    svc = SVC(kernel="linear", C=1.0, class_weight=class_weight).fit(x, y)
    return svc.dual_coef_ @ svc.support_vectors_, float(svc.intercept_[0])


def _nb_logs(x: np.ndarray, y: np.ndarray, weights: np.ndarray | None
             ) -> tuple[np.ndarray, np.ndarray]:
    sw = np.ones(len(y)) if weights is None else weights[y.astype(np.intp)]
    onehot = np.stack([(y == 0) * sw, (y == 1) * sw], axis=0)
    class_count = onehot.sum(axis=1)
    feature_count = onehot @ (x > 0)
    flp = np.log(feature_count + 1.0) - np.log(class_count + 2.0)[:, None]
    return flp, np.log(class_count) - np.log(class_count.sum())


def _fit_nb(x: np.ndarray, y: np.ndarray, weights: np.ndarray | None
            ) -> tuple[np.ndarray, float]:
    """Bernoulli naive Bayes (alpha = 1) as its log-odds, a linear function of x.

    Written out because sklearn's BernoulliNB spends ~2 ms per 28-sample fit in validation,
    ~100x the arithmetic; the formulas are BernoulliNB's (tests compare the predictions).
    """
    flp, prior = _nb_logs(x, y, weights)
    neg = np.log(1.0 - np.exp(flp))
    w = (flp[1] - neg[1]) - (flp[0] - neg[0])
    b = (prior[1] + neg[1].sum()) - (prior[0] + neg[0].sum())
    return w, float(b)


def _fit_nb_sklearn(x: np.ndarray, y: np.ndarray, weights: np.ndarray | None
                    ) -> tuple[np.ndarray, float]:
    from sklearn.naive_bayes import BernoulliNB

    sw = None if weights is None else weights[y.astype(np.intp)]
    nb = BernoulliNB(alpha=1.0).fit(x, y, sample_weight=sw)
    flp = nb.feature_log_prob_
    neg = np.log(1.0 - np.exp(flp))
    w = (flp[1] - neg[1]) - (flp[0] - neg[0])
    b = (nb.class_log_prior_[1] + neg[1].sum()) - (nb.class_log_prior_[0] + neg[0].sum())
    return w, float(b)


def fit_model(x: np.ndarray, y: np.ndarray, classifier: str = "svm",
              class_weight: str | None = None, engine: str = "libsvm") -> Model:
    """Fit ``classifier`` on inputs ``x`` and outcomes ``y`` (bool); see the module docstring."""
    if classifier not in CLASSIFIERS:
        raise DomainError(f"unknown classifier {classifier!r}; choose one of {', '.join(CLASSIFIERS)}")
    if engine not in ("libsvm", "sklearn"):
        raise DomainError(f"engine is 'libsvm' or 'sklearn', not {engine!r}")
    threshold = 0.5 if classifier == "tree" else 0.0
    y = np.asarray(y, dtype=bool)
    n, pos = int(len(y)), int(y.sum())
    if n == 0:
        raise DomainError("cannot train on an empty training set; record interactions first")
    if pos in (0, n):
        return Model("constant", threshold, constant=bool(pos), examples=n, positives=pos,
                     classifier=classifier)
    yf = y.astype(np.float64)
    if classifier == "svm":
        if engine == "sklearn":
            w, b = _fit_svm_sklearn(x, yf, class_weight)
        else:
            w, b = _fit_svm_fast(x, yf, class_weight)
        return Model("linear", threshold, w=np.ascontiguousarray(w[0]), b=b, examples=n,
                     positives=pos, classifier=classifier)
    if classifier == "naive-bayes":
        weights = None if class_weight is None else class_weights(yf, class_weight)
        if engine == "sklearn":
            w, b = _fit_nb_sklearn(x, yf, weights)
        else:
            w, b = _fit_nb(x, yf, weights)
        return Model("linear", 0.0, w=w, b=b, examples=n, positives=pos, classifier=classifier,
                     log_odds=True)
    import sklearn
    from sklearn.tree import DecisionTreeClassifier

    est = DecisionTreeClassifier(criterion="entropy", min_samples_leaf=2, random_state=0,
                                 class_weight=class_weight)
    # Inputs are exact 0/1 values: skipping sklearn's per-call validation halves the cost.
    with sklearn.config_context(skip_parameter_validation=True, assume_finite=True):
        est.fit(np.asarray(x, dtype=np.float32), yf, check_input=False)
    return Model("proba", threshold, estimator=est, examples=n, positives=pos,
                 classifier=classifier)


class Learner:
    """A robot's learner, fed one interaction at a time.

    Args:
        domain: the domain whose objects and actions are encoded.
        classifier: ``svm`` (default), ``naive-bayes`` or ``tree``.
        class_weight: None (default) or ``balanced``.
        train_every: retrain automatically after every ``train_every`` added interactions
            (the paper trains once, after N = 28); None trains only on :meth:`fit`.
        engine: ``libsvm`` (default, fast) or ``sklearn`` (through SVC; same results).
    """

    def __init__(self, domain: Domain, classifier: str = "svm", class_weight: str | None = None,
                 train_every: int | None = None, engine: str = "libsvm") -> None:
        if classifier not in CLASSIFIERS:
            raise DomainError(
                f"unknown classifier {classifier!r}; choose one of {', '.join(CLASSIFIERS)}")
        if train_every is not None and int(train_every) < 1:
            raise DomainError(f"train_every must be at least 1, not {train_every}")
        self.domain = domain
        self.classifier = classifier
        self.class_weight = class_weight
        self.train_every = train_every
        self.engine = engine
        self.interactions: list[Interaction] = []
        self._objects: list[int] = []
        self._actions: list[int] = []
        self.model: Model | None = None
        self.version = 0

    def add(self, interaction: Interaction) -> bool:
        """Add an interaction to the training set; returns True if it triggered a training."""
        o, a = self.domain.interaction_indices(interaction)
        self.interactions.append(interaction)
        self._objects.append(o)
        self._actions.append(a)
        if self.train_every and len(self.interactions) % self.train_every == 0:
            self.fit()
            return True
        return False

    def training_set(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y): the one-hot inputs and outcomes of every added interaction, in order."""
        x = self.domain.encode_indices(np.array(self._objects, dtype=np.intp),
                                       np.array(self._actions, dtype=np.intp))
        y = np.array([i.sound for i in self.interactions], dtype=bool)
        return x.reshape(len(self.interactions), self.domain.n_values), y

    def fit(self) -> Model:
        """Train on every interaction so far (batch) and return the model."""
        x, y = self.training_set()
        self.model = fit_model(x, y, self.classifier, self.class_weight, self.engine)
        self.version += 1
        return self.model

    @property
    def trained(self) -> bool:
        return self.model is not None

    def _require(self) -> Model:
        if self.model is None:
            raise DomainError("the learner has no model yet; add interactions and call fit()")
        return self.model

    def confidences(self) -> np.ndarray:
        """(n_objects, n_actions) confidence of sound for every object-action pair."""
        model = self._require()
        return model.scores(self.domain.pairs_x).reshape(self.domain.n_objects,
                                                         self.domain.n_actions)

    def predictions(self) -> np.ndarray:
        """(n_objects, n_actions) predicted sound for every pair."""
        return self.confidences() > self._require().threshold

    def predict(self, obj: str | ObjectSpec, action: str | ActionSpec) -> bool:
        """Does the model predict that ``action`` on ``obj`` makes a sound?"""
        model = self._require()
        return bool(model.predict(self.domain.encode(obj, action)[None, :])[0])

    def confidence(self, obj: str | ObjectSpec, action: str | ActionSpec) -> float:
        """The model's confidence that ``action`` on ``obj`` makes a sound."""
        return float(self._require().scores(self.domain.encode(obj, action)[None, :])[0])

    def decide(self, rng: np.random.Generator | None = None,
               layout: Iterable[str | ObjectSpec] | None = None
               ) -> tuple[ObjectSpec, ActionSpec, float] | None:
        """"Make a sound" (Sect. 7.1.2): the pair with the highest confidence of sound.

        Only objects of ``layout`` are candidates (default: all). Returns None when no
        candidate is predicted to sound (the model knows no way to make a sound). Exact ties
        go to a random pair (``rng``; the first pair without one).
        """
        conf = self.confidences()
        if layout is not None:
            mask = np.zeros(self.domain.n_objects, bool)
            for o in layout:
                mask[self.domain.object_index(o)] = True
            conf = np.where(mask[:, None], conf, -np.inf)
        flat = conf.ravel()
        best = flat.max()
        if not best > self._require().threshold:
            return None
        tied = np.flatnonzero(flat == best)
        pick = int(tied[rng.integers(len(tied))]) if rng is not None else int(tied[0])
        o, a = divmod(pick, self.domain.n_actions)
        return self.domain.objects[o], self.domain.actions[a], float(best)
