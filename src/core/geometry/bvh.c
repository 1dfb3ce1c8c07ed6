/* bvh.c — binned-SAH BVH construction (Wald 2007, "On fast Construction of
 * SAH-based Bounding Volume Hierarchies"), on all cores.
 *
 * The top of the tree is built on one thread until every open range is
 * below SUBTREE_SIZE primitives (a size that does not depend on the thread
 * count); the subtrees are then built by the workers, each into its own
 * array, and the whole is flattened depth first. Every split depends only
 * on the range it splits, so the tree is the same for any thread count. */
#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "../internal/bvh.h"

#define BINS 16
#define SUBTREE_SIZE 8192
/* SAH costs, in units of one primitive intersection. */
#define TRAVERSAL_COST 3.0

typedef struct box3 {
    float lo[3], hi[3];
} box3;

static box3 box_empty(void)
{
    return (box3){{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
}

static void box_grow(box3 *b, const float lo[3], const float hi[3])
{
    for (int a = 0; a < 3; a++) {
        b->lo[a] = lo[a] < b->lo[a] ? lo[a] : b->lo[a];
        b->hi[a] = hi[a] > b->hi[a] ? hi[a] : b->hi[a];
    }
}

static double box_area(const box3 *b)
{
    double dx = (double)b->hi[0] - b->lo[0], dy = (double)b->hi[1] - b->lo[1],
           dz = (double)b->hi[2] - b->lo[2];
    if (!(dx >= 0.0))
        return 0.0;
    return dx * dy + dy * dz + dz * dx;
}

/* A node while building: children are indices in the same array, or, for
 * a leaf of the top tree that a worker will fill, `task` ≥ 0. */
typedef struct build_node {
    box3 box;
    uint32_t left, right;
    uint32_t begin, count; /* leaf range in order[] */
    int32_t task;
} build_node;

typedef struct node_array {
    build_node *nodes;
    uint32_t count, capacity;
    int depth;
} node_array;

typedef struct builder {
    const bvh_box *boxes;
    float *centroids; /* 3 per primitive, box centres */
    uint32_t *order;
    bool failed;
} builder;

/* Room for one more item in a growable array of `count` of `capacity`
 * items of `size` bytes (doubling from 64); false when out of memory. */
static bool room_for_one(void **items, uint32_t count, uint32_t *capacity, size_t size)
{
    if (count < *capacity)
        return true;
    uint32_t grown_capacity = *capacity ? *capacity * 2 : 64;
    void *grown = realloc(*items, size * grown_capacity);
    if (!grown)
        return false;
    *items = grown;
    *capacity = grown_capacity;
    return true;
}

static uint32_t node_new(node_array *a)
{
    void *nodes = a->nodes;
    bool room = room_for_one(&nodes, a->count, &a->capacity, sizeof *a->nodes);
    a->nodes = nodes;
    if (!room)
        return UINT32_MAX;
    memset(&a->nodes[a->count], 0, sizeof a->nodes[0]);
    a->nodes[a->count].task = -1;
    return a->count++;
}

typedef struct split {
    int axis, bin; /* left side: bins < bin */
    double cost;
    box3 centroid_box;
} split;

/* Bins the centroids of order[begin, end) on all three axes and returns
 * the cheapest SAH split (cost relative to the parent's area). */
static split find_split(const builder *b, uint32_t begin, uint32_t end, const box3 *bounds)
{
    box3 cb = box_empty();
    for (uint32_t i = begin; i < end; i++) {
        const float *c = &b->centroids[3 * (size_t)b->order[i]];
        box_grow(&cb, c, c);
    }
    split best = {-1, 0, INFINITY, cb};
    double parent_area = box_area(bounds);
    for (int axis = 0; axis < 3; axis++) {
        double extent = (double)cb.hi[axis] - cb.lo[axis];
        if (!(extent > 0.0))
            continue;
        double k = BINS * (1.0 - 1e-6) / extent;
        box3 bin_box[BINS];
        uint32_t bin_count[BINS] = {0};
        for (int i = 0; i < BINS; i++)
            bin_box[i] = box_empty();
        for (uint32_t i = begin; i < end; i++) {
            uint32_t p = b->order[i];
            int bin = (int)((b->centroids[3 * (size_t)p + axis] - cb.lo[axis]) * k);
            bin = bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin;
            bin_count[bin]++;
            box_grow(&bin_box[bin], b->boxes[p].lo, b->boxes[p].hi);
        }
        double right_area[BINS];
        uint32_t right_count[BINS];
        box3 acc = box_empty();
        uint32_t n = 0;
        for (int i = BINS - 1; i > 0; i--) {
            box_grow(&acc, bin_box[i].lo, bin_box[i].hi);
            n += bin_count[i];
            right_area[i] = box_area(&acc);
            right_count[i] = n;
        }
        acc = box_empty();
        n = 0;
        for (int i = 1; i < BINS; i++) {
            box_grow(&acc, bin_box[i - 1].lo, bin_box[i - 1].hi);
            n += bin_count[i - 1];
            if (n == 0 || right_count[i] == 0)
                continue;
            double cost = TRAVERSAL_COST + (box_area(&acc) * n + right_area[i] * right_count[i]) /
                                               (parent_area > 0.0 ? parent_area : 1.0);
            if (cost < best.cost)
                best = (split){axis, i, cost, cb};
        }
    }
    return best;
}

/* Moves the primitives left of the split to the front; returns the middle. */
static uint32_t partition(builder *b, uint32_t begin, uint32_t end, const split *s)
{
    double k = BINS * (1.0 - 1e-6) / ((double)s->centroid_box.hi[s->axis] - s->centroid_box.lo[s->axis]);
    uint32_t i = begin, j = end;
    while (i < j) {
        uint32_t p = b->order[i];
        int bin = (int)((b->centroids[3 * (size_t)p + s->axis] - s->centroid_box.lo[s->axis]) * k);
        bin = bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin;
        if (bin < s->bin) {
            i++;
        } else {
            b->order[i] = b->order[--j];
            b->order[j] = p;
        }
    }
    return i;
}

static box3 range_bounds(const builder *b, uint32_t begin, uint32_t end)
{
    box3 box = box_empty();
    for (uint32_t i = begin; i < end; i++)
        box_grow(&box, b->boxes[b->order[i]].lo, b->boxes[b->order[i]].hi);
    return box;
}

typedef struct range_task {
    uint32_t node; /* in the top array */
    uint32_t begin, end;
    int depth;
} range_task;

typedef struct task_list {
    range_task *items;
    uint32_t count, capacity;
} task_list;

static bool task_push(task_list *l, range_task t)
{
    void *items = l->items;
    bool room = room_for_one(&items, l->count, &l->capacity, sizeof *l->items);
    l->items = items;
    if (!room)
        return false;
    l->items[l->count++] = t;
    return true;
}

/* Builds order[begin, end) under node `self` of `a`. With `deferred` set,
 * ranges of at most SUBTREE_SIZE become tasks instead (the top tree). */
static void build_range(builder *b, node_array *a, uint32_t self, uint32_t begin, uint32_t end,
                        int depth, task_list *deferred)
{
    /* Explicit stack of (node, range) pairs: depth-first, left first. */
    range_task stack[BVH_STACK * 2];
    int top = 0;
    stack[top++] = (range_task){self, begin, end, depth};
    while (top > 0 && !b->failed) {
        range_task t = stack[--top];
        uint32_t n = t.end - t.begin;
        if (deferred && n <= SUBTREE_SIZE) {
            a->nodes[t.node].task = (int32_t)deferred->count;
            if (!task_push(deferred, t))
                b->failed = true;
            continue;
        }
        box3 box = range_bounds(b, t.begin, t.end);
        build_node *node = &a->nodes[t.node];
        node->box = box;
        node->begin = t.begin;
        node->count = n;
        if (t.depth > a->depth)
            a->depth = t.depth;
        if (n <= 1)
            continue;
        uint32_t mid;
        if (t.depth < BVH_SAH_DEPTH) {
            split s = find_split(b, t.begin, t.end, &box);
            if (s.axis < 0) {
                if (n <= BVH_MAX_LEAF)
                    continue;
                mid = t.begin + n / 2; /* all centroids equal: any split is as good */
            } else {
                if (n <= BVH_MAX_LEAF && s.cost >= (double)n)
                    continue;
                mid = partition(b, t.begin, t.end, &s);
            }
        } else {
            mid = t.begin + n / 2;
        }
        uint32_t left = node_new(a), right = node_new(a);
        if (left == UINT32_MAX || right == UINT32_MAX) {
            b->failed = true;
            return;
        }
        a->nodes[t.node].left = left;
        a->nodes[t.node].right = right;
        a->nodes[t.node].count = 0;
        stack[top++] = (range_task){right, mid, t.end, t.depth + 1};
        stack[top++] = (range_task){left, t.begin, mid, t.depth + 1};
    }
}

typedef struct workers {
    builder *b;
    task_list *tasks;
    node_array *subtrees;
    atomic_uint next;
    atomic_bool failed;
} workers;

static void *build_worker(void *arg)
{
    workers *w = arg;
    for (;;) {
        uint32_t i = atomic_fetch_add(&w->next, 1);
        if (i >= w->tasks->count)
            return NULL;
        range_task t = w->tasks->items[i];
        node_array *a = &w->subtrees[i];
        builder local = *w->b;
        local.failed = false;
        uint32_t root = node_new(a);
        if (root == UINT32_MAX) {
            atomic_store(&w->failed, true);
            continue;
        }
        build_range(&local, a, root, t.begin, t.end, t.depth, NULL);
        if (local.failed)
            atomic_store(&w->failed, true);
    }
}

static uint32_t count_nodes(const node_array *top, const node_array *subtrees)
{
    uint32_t n = top->count;
    for (uint32_t i = 0; i < top->count; i++)
        if (top->nodes[i].task >= 0)
            n += subtrees[top->nodes[i].task].count - 1;
    return n;
}

/* Writes the tree depth first: a node's first child follows it. */
static void flatten(bvh *out, const node_array *top, const node_array *subtrees)
{
    typedef struct pending {
        const node_array *array;
        uint32_t node;
        uint32_t parent; /* output index whose `index` receives this node, or UINT32_MAX */
    } pending;
    pending stack[2 * BVH_STACK + 8];
    int depth = 0;
    uint32_t next = 0;
    stack[depth++] = (pending){top, 0, UINT32_MAX};
    while (depth > 0) {
        pending p = stack[--depth];
        const build_node *n = &p.array->nodes[p.node];
        if (n->task >= 0) {
            p.array = &subtrees[n->task];
            p.node = 0;
            n = &p.array->nodes[0];
        }
        uint32_t at = next++;
        if (p.parent != UINT32_MAX)
            out->nodes[p.parent].index = at;
        bvh_node *o = &out->nodes[at];
        memcpy(o->bounds[0], n->box.lo, sizeof o->bounds[0]);
        memcpy(o->bounds[1], n->box.hi, sizeof o->bounds[1]);
        if (n->count > 0) {
            o->index = n->begin;
            o->count = n->count;
            continue;
        }
        o->count = 0;
        stack[depth++] = (pending){p.array, n->right, at};
        stack[depth++] = (pending){p.array, n->left, UINT32_MAX};
    }
}

rt_status bvh_build(bvh *out, const bvh_box *boxes, uint32_t count, int threads)
{
    memset(out, 0, sizeof *out);
    builder b = {boxes, malloc(sizeof(float) * 3 * (size_t)count), malloc(sizeof(uint32_t) * count),
                 false};
    node_array top = {0};
    task_list tasks = {0};
    node_array *subtrees = NULL;
    rt_status status = RT_ERR_NOMEM;
    if (!b.centroids || !b.order)
        goto done;
    for (uint32_t i = 0; i < count; i++) {
        b.order[i] = i;
        for (int a = 0; a < 3; a++)
            b.centroids[3 * (size_t)i + a] = 0.5f * boxes[i].lo[a] + 0.5f * boxes[i].hi[a];
    }
    if (node_new(&top) == UINT32_MAX)
        goto done;
    build_range(&b, &top, 0, 0, count, 1, &tasks);
    subtrees = calloc(tasks.count + 1, sizeof *subtrees);
    if (b.failed || !subtrees)
        goto done;
    workers w = {&b, &tasks, subtrees, 0, false};
    int extra = threads - 1 < (int)tasks.count - 1 ? threads - 1 : (int)tasks.count - 1;
    pthread_t ids[RT_MAX_THREADS];
    int started = 0;
    for (; started < extra && started < RT_MAX_THREADS; started++)
        if (pthread_create(&ids[started], NULL, build_worker, &w) != 0)
            break;
    build_worker(&w);
    for (int i = 0; i < started; i++)
        pthread_join(ids[i], NULL);
    if (atomic_load(&w.failed))
        goto done;
    out->node_count = count_nodes(&top, subtrees);
    out->nodes = malloc(sizeof *out->nodes * out->node_count);
    if (!out->nodes)
        goto done;
    flatten(out, &top, subtrees);
    out->depth = top.depth;
    for (uint32_t i = 0; i < tasks.count; i++)
        out->depth = subtrees[i].depth > out->depth ? subtrees[i].depth : out->depth;
    out->order = b.order;
    out->prim_count = count;
    b.order = NULL;
    status = RT_OK;
done:
    for (uint32_t i = 0; subtrees && i < tasks.count; i++)
        free(subtrees[i].nodes);
    free(subtrees);
    free(tasks.items);
    free(top.nodes);
    free(b.centroids);
    free(b.order);
    if (status != RT_OK)
        bvh_free(out);
    return status;
}

static double node_area(const bvh_node *n)
{
    double dx = (double)n->bounds[1][0] - n->bounds[0][0], dy = (double)n->bounds[1][1] - n->bounds[0][1],
           dz = (double)n->bounds[1][2] - n->bounds[0][2];
    return dx * dy + dy * dz + dz * dx;
}

/* The up to `width` descendants a wide node holds for binary inner node
 * `i`: its children, then repeatedly the largest inner one replaced by its
 * own two. */
static int wide_children(const bvh *b, uint32_t i, int width, uint32_t kids[8])
{
    int n = 2;
    kids[0] = i + 1;
    kids[1] = b->nodes[i].index;
    while (n < width) {
        int widest = -1;
        double area = -1.0;
        for (int k = 0; k < n; k++)
            if (b->nodes[kids[k]].count == 0 && node_area(&b->nodes[kids[k]]) > area)
                widest = k, area = node_area(&b->nodes[kids[k]]);
        if (widest < 0)
            break;
        uint32_t inner = kids[widest];
        kids[widest] = inner + 1;
        kids[n++] = b->nodes[inner].index;
    }
    return n;
}

/* A W-wide node is W·8 floats of bounds, then W indices, then W counts:
 * bvh_quad and bvh_oct, written here through one layout. */
_Static_assert(sizeof(bvh_quad) == 32 * 4 && offsetof(bvh_quad, index) == 4 * 6 * 4 &&
                   offsetof(bvh_quad, count) == 4 * 7 * 4,
               "bvh_quad layout");
_Static_assert(sizeof(bvh_oct) == 32 * 8 && offsetof(bvh_oct, index) == 4 * 6 * 8 &&
                   offsetof(bvh_oct, count) == 4 * 7 * 8,
               "bvh_oct layout");

void *bvh_wide_make(const bvh *b, int width, uint32_t *count)
{
    /* Depth-first: each node's inner children get the next free nodes. A
     * node has at least two children, so there are fewer wide nodes than
     * binary inner ones, node_count / 2. */
    size_t capacity = (size_t)b->node_count / 2 + 2, words = 8 * (size_t)width;
    /* Cache-line aligned: a node then spans whole lines (its size, 32·W
     * bytes, is a multiple of 64, as aligned_alloc wants). */
    uint32_t *nodes = aligned_alloc(64, sizeof(uint32_t) * words * capacity);
    uint32_t *source = malloc(sizeof(uint32_t) * capacity);
    if (!nodes || !source) {
        free(nodes);
        free(source);
        return NULL;
    }
    uint32_t made = 1, next = 0;
    source[0] = 0;
    while (next < made) {
        uint32_t *node = &nodes[words * next];
        float *bounds = (float *)node;
        uint32_t *index = node + 6 * width, *counts = node + 7 * width;
        uint32_t kids[8];
        int n = wide_children(b, source[next++], width, kids);
        for (int k = 0; k < width; k++) {
            for (int a = 0; a < 3; a++) {
                bounds[(2 * a) * width + k] = k < n ? b->nodes[kids[k]].bounds[0][a] : INFINITY;
                bounds[(2 * a + 1) * width + k] = k < n ? b->nodes[kids[k]].bounds[1][a] : -INFINITY;
            }
            index[k] = 0;
            counts[k] = 0;
            if (k >= n)
                continue;
            const bvh_node *c = &b->nodes[kids[k]];
            if (c->count) {
                index[k] = c->index;
                counts[k] = c->count;
            } else {
                source[made] = kids[k];
                index[k] = made++;
            }
        }
    }
    free(source);
    *count = made;
    return nodes;
}

void bvh_free(bvh *b)
{
    free(b->nodes);
    free(b->order);
    memset(b, 0, sizeof *b);
}

static bool node_overlaps(const bvh_node *n, const bvh_box *q)
{
    for (int a = 0; a < 3; a++)
        if (!(n->bounds[0][a] <= q->hi[a] && q->lo[a] <= n->bounds[1][a]))
            return false;
    return true;
}

bool bvh_each_overlap(const bvh *b, const bvh_box *query, bool (*visit)(void *context, uint32_t i),
                      bool (*skip)(void *context, const float bounds[2][3]), void *context)
{
    if (b->node_count == 0)
        return true;
    uint32_t stack[BVH_STACK];
    int depth = 0;
    stack[depth++] = 0;
    while (depth > 0) {
        const bvh_node *n = &b->nodes[stack[--depth]];
        if (!node_overlaps(n, query) || (skip && skip(context, n->bounds)))
            continue;
        if (n->count > 0) {
            for (uint32_t k = 0; k < n->count; k++)
                if (!visit(context, b->order[n->index + k]))
                    return false;
            continue;
        }
        stack[depth++] = n->index;
        stack[depth++] = (uint32_t)(n - b->nodes) + 1;
    }
    return true;
}

bvh_box bvh_sphere_box(const rt_sphere *s)
{
    const double c[3] = {s->center.x, s->center.y, s->center.z};
    bvh_box b;
    for (int a = 0; a < 3; a++) {
        b.lo[a] = nextafterf((float)(c[a] - s->radius), -INFINITY);
        b.hi[a] = nextafterf((float)(c[a] + s->radius), INFINITY);
    }
    return b;
}
