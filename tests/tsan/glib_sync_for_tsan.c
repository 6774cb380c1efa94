/* GLib's GMutex and GCond for ThreadSanitizer builds only (CPLSLAM_TSAN).
 *
 * On Linux GLib implements GMutex and GCond on raw futexes, which
 * ThreadSanitizer cannot see: every message LCM's memq:// provider hands from
 * a publishing thread to the thread in lcm_handle() (a GQueue under a GMutex)
 * would be reported as a data race. Defined in the test executable, these
 * functions take the place of GLib's for every caller outside GLib itself
 * (liblcm calls them through its PLT), on pthread mutexes and condition
 * variables that ThreadSanitizer intercepts. GLib's own internal calls keep
 * its futex versions, on objects only GLib touches; the objects liblcm
 * creates through GLib (g_static_mutex_get_mutex_impl, g_mutex_new,
 * g_cond_new) are therefore made here too. GRecMutex, GRWLock and threads are
 * pthread-based in GLib already and need nothing. Never linked into cplslamd.
 */
#define GLIB_DISABLE_DEPRECATION_WARNINGS
#include <glib.h>
#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <time.h>

static void* checked_malloc(size_t size) {
  void* p = calloc(1, size);
  if (!p) abort();
  return p;
}

/* The pthread object lives behind the GMutex's / GCond's pointer word, made
 * on first use by whichever thread gets there first (a zeroed GMutex is a
 * valid unlocked one, as in GLib). */
static void* made_on_first_use(gpointer* slot, size_t size, void (*init)(void*), void (*destroy)(void*)) {
  void* impl = __atomic_load_n(slot, __ATOMIC_ACQUIRE);
  if (impl) return impl;
  void* fresh = checked_malloc(size);
  init(fresh);
  void* expected = NULL;
  if (__atomic_compare_exchange_n(slot, &expected, fresh, 0, __ATOMIC_ACQ_REL, __ATOMIC_ACQUIRE)) return fresh;
  destroy(fresh);
  free(fresh);
  return expected;
}

static void init_mutex(void* m) { pthread_mutex_init(m, NULL); }
static void destroy_mutex(void* m) { pthread_mutex_destroy(m); }
static void init_cond(void* c) {
  pthread_condattr_t attr;
  pthread_condattr_init(&attr);
  pthread_condattr_setclock(&attr, CLOCK_MONOTONIC); /* g_cond_wait_until's clock */
  pthread_cond_init(c, &attr);
  pthread_condattr_destroy(&attr);
}
static void destroy_cond(void* c) { pthread_cond_destroy(c); }

/* The object made_on_first_use made, if any, destroyed and freed. */
static void unmade(gpointer* slot, void (*destroy)(void*)) {
  if (*slot) {
    destroy(*slot);
    free(*slot);
  }
  *slot = NULL;
}

static pthread_mutex_t* mutex_impl(GMutex* mutex) {
  return made_on_first_use(&mutex->p, sizeof(pthread_mutex_t), init_mutex, destroy_mutex);
}

static pthread_cond_t* cond_impl(GCond* cond) {
  return made_on_first_use(&cond->p, sizeof(pthread_cond_t), init_cond, destroy_cond);
}

void g_mutex_init(GMutex* mutex) { mutex->p = NULL; }

void g_mutex_clear(GMutex* mutex) { unmade(&mutex->p, destroy_mutex); }

void g_mutex_lock(GMutex* mutex) {
  if (pthread_mutex_lock(mutex_impl(mutex)) != 0) abort();
}

void g_mutex_unlock(GMutex* mutex) {
  if (pthread_mutex_unlock(mutex_impl(mutex)) != 0) abort();
}

gboolean g_mutex_trylock(GMutex* mutex) { return pthread_mutex_trylock(mutex_impl(mutex)) == 0; }

GMutex* g_mutex_new(void) { return checked_malloc(sizeof(GMutex)); }

void g_mutex_free(GMutex* mutex) {
  g_mutex_clear(mutex);
  free(mutex);
}

/* GStaticMutex: a pointer to a GMutex made on first use (G_STATIC_MUTEX_INIT
 * sets it to NULL). */
static pthread_mutex_t static_mutex_creation = PTHREAD_MUTEX_INITIALIZER;

void g_static_mutex_init(GStaticMutex* mutex) { mutex->mutex = NULL; }

GMutex* g_static_mutex_get_mutex_impl(GStaticMutex* mutex) {
  GMutex* result = __atomic_load_n(&mutex->mutex, __ATOMIC_ACQUIRE);
  if (result) return result;
  pthread_mutex_lock(&static_mutex_creation);
  result = mutex->mutex;
  if (!result) {
    result = g_mutex_new();
    __atomic_store_n(&mutex->mutex, result, __ATOMIC_RELEASE);
  }
  pthread_mutex_unlock(&static_mutex_creation);
  return result;
}

void g_static_mutex_free(GStaticMutex* mutex) {
  if (mutex->mutex) g_mutex_free(mutex->mutex);
  mutex->mutex = NULL;
}

void g_cond_init(GCond* cond) { cond->p = NULL; }

void g_cond_clear(GCond* cond) { unmade(&cond->p, destroy_cond); }

void g_cond_wait(GCond* cond, GMutex* mutex) {
  if (pthread_cond_wait(cond_impl(cond), mutex_impl(mutex)) != 0) abort();
}

void g_cond_signal(GCond* cond) { pthread_cond_signal(cond_impl(cond)); }

void g_cond_broadcast(GCond* cond) { pthread_cond_broadcast(cond_impl(cond)); }

/* end_time: g_get_monotonic_time() microseconds. */
gboolean g_cond_wait_until(GCond* cond, GMutex* mutex, gint64 end_time) {
  struct timespec until;
  until.tv_sec = (time_t)(end_time / 1000000);
  until.tv_nsec = (long)((end_time % 1000000) * 1000);
  return pthread_cond_timedwait(cond_impl(cond), mutex_impl(mutex), &until) != ETIMEDOUT;
}

GCond* g_cond_new(void) { return checked_malloc(sizeof(GCond)); }

void g_cond_free(GCond* cond) {
  g_cond_clear(cond);
  free(cond);
}

/* abs_time: wall-clock time (GTimeVal); NULL waits without a limit. */
gboolean g_cond_timed_wait(GCond* cond, GMutex* mutex, GTimeVal* abs_time) {
  if (!abs_time) {
    g_cond_wait(cond, mutex);
    return TRUE;
  }
  struct timespec now_real, now_mono;
  clock_gettime(CLOCK_REALTIME, &now_real);
  clock_gettime(CLOCK_MONOTONIC, &now_mono);
  const gint64 left_us = ((gint64)abs_time->tv_sec - now_real.tv_sec) * 1000000 + abs_time->tv_usec -
                         now_real.tv_nsec / 1000;
  const gint64 mono_us = (gint64)now_mono.tv_sec * 1000000 + now_mono.tv_nsec / 1000;
  return g_cond_wait_until(cond, mutex, mono_us + left_us);
}
