/* A shared library without fbtrace's entry point: what a mental ray shader library looks like
 * to fbtrace (tests of the refusal message). */
int not_a_shader(int x) {
    return x + 1;
}
